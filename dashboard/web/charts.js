// Line charts on a 2D canvas, for Fig. 4, Fig. 3a and the replay's sensor series, and the replay's
// gait figure (footfall bars and the body's forward position): no chart library.
"use strict";

const Charts = (() => {
  const PAD = { left: 56, right: 12, top: 14, bottom: 34 };

  function niceTicks(lo, hi, count) {
    if (!(hi > lo)) { hi = lo + 1; }
    const raw = (hi - lo) / count, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
    const ticks = [];
    for (let t = Math.ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) ticks.push(+t.toFixed(10));
    return ticks;
  }

  // Draws `opts` on `canvas`:
  //   series: [{x: [..], y: [..], color, width, lo: [..], hi: [..] (an error band), dots, steps,
  //             dash: [on, off, ...] (a dashed line), label (written after its last point with endLabels)}],
  //   marks: [{x, color}] (vertical ticks), cursor: x (a vertical line), xLabel, yLabel,
  //   xTickLabels: [names] (categorical x at 0, 1, ...), xPad (room beside the first and last, in x units),
  //   yMin, yMax, panels (split vertically), endLabels,
  //   hlines: [{y, label}] (dotted horizontal guides, drawn where they fall inside the y range),
  //   legend: [[label, color, dash]] (top left).
  function draw(canvas, opts) {
    const ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height;
    ctx.clearRect(0, 0, W, H);
    let xs = [], ys = [];
    for (const s of opts.series) {
      xs = xs.concat(s.x);
      ys = ys.concat(s.y.filter((v) => v !== null), (s.hi || []).filter((v) => v !== null),
                     (s.lo || []).filter((v) => v !== null));
    }
    if (!xs.length) {
      ctx.fillStyle = "#888";
      ctx.fillText(opts.empty || "nothing to draw yet", PAD.left, H / 2);
      return;
    }
    let x0 = Math.min(...xs), x1 = Math.max(...xs);
    if (opts.xTickLabels) { x0 = 0; x1 = Math.max(1, opts.xTickLabels.length - 1); }
    if (opts.xPad) { x0 -= opts.xPad; x1 += opts.xPad; }
    let y0 = opts.yMin !== undefined ? opts.yMin : Math.min(...ys);
    let y1 = opts.yMax !== undefined ? opts.yMax : Math.max(...ys);
    if (!(x1 > x0)) x1 = x0 + 1;
    if (!(y1 > y0)) { y1 = y0 + 1; }
    const px = (x) => PAD.left + (x - x0) / (x1 - x0) * (W - PAD.left - PAD.right);
    const py = (y) => H - PAD.bottom - (y - y0) / (y1 - y0) * (H - PAD.top - PAD.bottom);

    // Axes and ticks.
    ctx.strokeStyle = "#999"; ctx.fillStyle = "#444"; ctx.lineWidth = 1; ctx.font = "11px sans-serif";
    ctx.beginPath(); ctx.moveTo(PAD.left, PAD.top); ctx.lineTo(PAD.left, H - PAD.bottom);
    ctx.lineTo(W - PAD.right, H - PAD.bottom); ctx.stroke();
    ctx.textAlign = "right";
    for (const t of niceTicks(y0, y1, 5)) {
      ctx.fillText(String(t), PAD.left - 4, py(t) + 4);
      ctx.strokeStyle = "#eee"; ctx.beginPath(); ctx.moveTo(PAD.left + 1, py(t)); ctx.lineTo(W - PAD.right, py(t)); ctx.stroke();
    }
    ctx.textAlign = "center";
    if (opts.xTickLabels) {
      const every = Math.ceil(opts.xTickLabels.length / 10);
      opts.xTickLabels.forEach((label, i) => { if (i % every === 0 || i === opts.xTickLabels.length - 1) ctx.fillText(label, px(i), H - PAD.bottom + 14); });
    } else {
      for (const t of niceTicks(x0, x1, 8)) ctx.fillText(String(t), px(t), H - PAD.bottom + 14);
    }
    if (opts.xLabel) ctx.fillText(opts.xLabel, (PAD.left + W - PAD.right) / 2, H - 4);
    if (opts.yLabel) { ctx.save(); ctx.translate(12, (PAD.top + H - PAD.bottom) / 2); ctx.rotate(-Math.PI / 2); ctx.fillText(opts.yLabel, 0, 0); ctx.restore(); }

    // Bands, then lines, then marks.
    for (const s of opts.series) {
      if (!s.lo || !s.hi) continue;
      ctx.fillStyle = s.color; ctx.globalAlpha = 0.15; ctx.beginPath();
      let started = false;
      s.x.forEach((x, i) => { if (s.hi[i] === null) return; if (!started) { ctx.moveTo(px(x), py(s.hi[i])); started = true; } else ctx.lineTo(px(x), py(s.hi[i])); });
      for (let i = s.x.length - 1; i >= 0; --i) if (s.lo[i] !== null) ctx.lineTo(px(s.x[i]), py(s.lo[i]));
      ctx.closePath(); ctx.fill(); ctx.globalAlpha = 1;
    }
    for (const s of opts.series) {
      ctx.strokeStyle = s.color; ctx.fillStyle = s.color; ctx.lineWidth = s.width || 1.5; ctx.setLineDash(s.dash || []);
      ctx.beginPath();
      let pen = false, last = null;
      s.x.forEach((x, i) => {
        const y = s.y[i];
        if (y === null || y === undefined) { pen = false; return; }
        if (!pen) { ctx.moveTo(px(x), py(y)); pen = true; }
        else if (s.steps && last !== null) { ctx.lineTo(px(x), py(last)); ctx.lineTo(px(x), py(y)); }
        else ctx.lineTo(px(x), py(y));
        last = y;
      });
      ctx.stroke();
      ctx.setLineDash([]);
      if (opts.endLabels && s.label) {
        const i = s.y.map((y) => y !== null && y !== undefined).lastIndexOf(true);
        if (i >= 0) { ctx.textAlign = "left"; ctx.fillText(s.label, px(s.x[i]) + 6, py(s.y[i]) + 4); }
      }
      if (s.dots) s.x.forEach((x, i) => { if (s.y[i] !== null) { ctx.beginPath(); ctx.arc(px(x), py(s.y[i]), 2.5, 0, 2 * Math.PI); ctx.fill(); } });
    }
    for (const m of opts.marks || []) {
      ctx.strokeStyle = m.color || "#c0392b"; ctx.lineWidth = 1.5; ctx.beginPath();
      ctx.moveTo(px(m.x), H - PAD.bottom); ctx.lineTo(px(m.x), H - PAD.bottom - 10); ctx.stroke();
    }
    for (const b of opts.bars || []) {  // shaded x ranges
      ctx.fillStyle = "rgba(0,0,0,0.08)"; ctx.fillRect(px(b[0]), PAD.top, Math.max(1, px(b[1]) - px(b[0])), H - PAD.top - PAD.bottom);
    }
    if (opts.cursor !== undefined) {
      ctx.strokeStyle = "#555"; ctx.setLineDash([4, 3]); ctx.beginPath();
      ctx.moveTo(px(opts.cursor), PAD.top); ctx.lineTo(px(opts.cursor), H - PAD.bottom); ctx.stroke(); ctx.setLineDash([]);
    }
    for (const h of opts.hlines || []) {
      if (h.y < y0 || h.y > y1) continue;
      ctx.strokeStyle = "#888"; ctx.lineWidth = 1; ctx.setLineDash([1, 3]); ctx.beginPath();
      ctx.moveTo(PAD.left + 1, py(h.y)); ctx.lineTo(W - PAD.right, py(h.y)); ctx.stroke(); ctx.setLineDash([]);
      if (h.label) { ctx.fillStyle = "#666"; ctx.textAlign = "right"; ctx.fillText(h.label, W - PAD.right - 2, py(h.y) - 3); }
    }
    if (opts.legend) {
      // Top left, where rising curves leave room; over a white box so that no line crosses the text.
      ctx.textAlign = "left"; let y = PAD.top + 10;
      const dashed = opts.legend.some(([, , dash]) => dash && dash.length);
      const swatch = dashed ? 24 : 10, x = PAD.left + 10;
      const width = Math.max(150, swatch + 8 + Math.max(...opts.legend.map(([label]) => ctx.measureText(label).width)));
      ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(x - 4, PAD.top, width, 14 * opts.legend.length + 6);
      for (const [label, color, dash] of opts.legend) {
        ctx.fillStyle = color; ctx.strokeStyle = color;
        if (dashed) {  // a piece of the line, dashed as it is
          ctx.lineWidth = 2; ctx.setLineDash(dash || []); ctx.beginPath(); ctx.moveTo(x, y - 3); ctx.lineTo(x + swatch, y - 3);
          ctx.stroke(); ctx.setLineDash([]);
        } else ctx.fillRect(x, y - 8, 10, 10);
        ctx.fillStyle = "#333"; ctx.fillText(label, x + swatch + 4, y + 1); y += 14;
      }
    }
  }

  // The gait figure on `canvas`: one row of bars per foot where it is down (the standard footfall
  // pattern), over time, above the main body's forward position x (m).
  //   opts: {time: [s], feet: [[label, [0|1 per row]]], forward: [m per row], cursor: s}
  function footfall(canvas, opts) {
    const ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height;
    ctx.clearRect(0, 0, W, H);
    const t = opts.time, n = t.length;
    if (!n || !opts.feet.length) {
      ctx.fillStyle = "#888"; ctx.fillText(opts.empty || "no foot contacts in this trace", PAD.left, H / 2);
      return;
    }
    const x0 = t[0], x1 = t[n - 1] > t[0] ? t[n - 1] : t[0] + 1;
    const left = PAD.left + 70, right = W - PAD.right;
    const px = (x) => left + (x - x0) / (x1 - x0) * (right - left);
    const barsBottom = Math.round(PAD.top + (H - PAD.top - PAD.bottom) * 0.55);
    const rowH = (barsBottom - PAD.top) / opts.feet.length;
    ctx.font = "11px sans-serif"; ctx.textAlign = "right";
    opts.feet.forEach(([label, down], f) => {
      const y = PAD.top + f * rowH;
      ctx.fillStyle = "#444"; ctx.fillText(label, left - 6, y + rowH / 2 + 4);
      ctx.fillStyle = "#f2f2f2"; ctx.fillRect(left, y + 1, right - left, rowH - 2);
      ctx.fillStyle = "#2c3e50";
      let start = null;
      for (let i = 0; i < n; ++i) {
        if (down[i] && start === null) start = i;
        if ((!down[i] || i === n - 1) && start !== null) {
          const end = down[i] ? i : i - 1;
          ctx.fillRect(px(t[start]), y + 2, Math.max(1, px(t[Math.min(n - 1, end + 1)]) - px(t[start])), rowH - 4);
          start = null;
        }
      }
    });
    // The forward position below.
    const fx = opts.forward, lo = Math.min(...fx), hi = Math.max(...fx) > lo ? Math.max(...fx) : lo + 1;
    const top = barsBottom + 14, bottom = H - PAD.bottom;
    const py = (v) => bottom - (v - lo) / (hi - lo) * (bottom - top);
    ctx.strokeStyle = "#999"; ctx.lineWidth = 1; ctx.beginPath();
    ctx.moveTo(left, top); ctx.lineTo(left, bottom); ctx.lineTo(right, bottom); ctx.stroke();
    ctx.fillStyle = "#444"; ctx.textAlign = "right";
    ctx.fillText(hi.toFixed(2) + " m", left - 4, top + 8); ctx.fillText(lo.toFixed(2) + " m", left - 4, bottom);
    ctx.fillText("forward x", left - 6, (top + bottom) / 2 + 4);
    ctx.textAlign = "center";
    for (const tick of niceTicks(x0, x1, 8)) ctx.fillText(String(tick), px(tick), bottom + 14);
    ctx.fillText("time (s)", (left + right) / 2, H - 4);
    ctx.strokeStyle = "#c0392b"; ctx.lineWidth = 1.5; ctx.beginPath();
    fx.forEach((v, i) => { if (i === 0) ctx.moveTo(px(t[i]), py(v)); else ctx.lineTo(px(t[i]), py(v)); });
    ctx.stroke();
    if (opts.cursor !== undefined) {
      ctx.strokeStyle = "#555"; ctx.setLineDash([4, 3]); ctx.beginPath();
      ctx.moveTo(px(opts.cursor), PAD.top); ctx.lineTo(px(opts.cursor), bottom); ctx.stroke(); ctx.setLineDash([]);
    }
  }

  return { draw, footfall };
})();
