// Line charts on a 2D canvas, for Fig. 4, Fig. 3a and the replay's sensor series: no chart library.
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
  //   series: [{x: [..], y: [..], color, width, lo: [..], hi: [..] (an error band), dots, steps}],
  //   marks: [{x, color}] (vertical ticks), cursor: x (a vertical line), xLabel, yLabel,
  //   xTickLabels: [names] (categorical x at 0, 1, ...), yMin, yMax, panels (split vertically).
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
      ctx.strokeStyle = s.color; ctx.fillStyle = s.color; ctx.lineWidth = s.width || 1.5; ctx.beginPath();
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
    if (opts.legend) {
      // Top left, where rising curves leave room; over a white box so that no line crosses the text.
      ctx.textAlign = "left"; let y = PAD.top + 10;
      const x = PAD.left + 10, width = 150;
      ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(x - 4, PAD.top, width, 14 * opts.legend.length + 6);
      for (const [label, color] of opts.legend) { ctx.fillStyle = color; ctx.fillRect(x, y - 8, 10, 10); ctx.fillStyle = "#333"; ctx.fillText(label, x + 14, y + 1); y += 14; }
    }
  }

  return { draw };
})();
