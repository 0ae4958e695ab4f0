-- The paper's Fig. 4, defined once (docs/schema.md, "Fig. 4's views"): per regime and trial, the
-- best 30 % of the runs by their current target distance, and the mean ± standard error of their
-- performance at each point of the budget, then at the end, under each of the two readings of
-- "performance" (docs/fig4-plan.md, "The measures"): P, the target distance (m), and G, the distance
-- gained (P minus the trial's initial distance); and per run whether it ever succeeded with the
-- target 3.0 m away or further (S3), a measure that does not depend on how performance is read.
--
-- TEMP views over the schema's tables and its run_performance_* views (every schema version has
-- them), so that a reader creates them on any campaign database, even one opened read-only, without
-- a migration: `chainlab dashboard` through store/fig4.h, `chainlab report` through
-- analysis/campaign_db.py, a person with `sqlite3 campaign.db` and `.read store/fig4.sql` (installed
-- as PREFIX/share/chainlab/store/fig4.sql). Running it again replaces them.
--
-- The rules (the paper's Fig. 4 and rulings.md):
-- - the best runs of a group: 30 % of its runs, rounded half up, at least one; ranked by current
--   target distance, ties by run id (the lower first); within a trial the same runs are the best by
--   G (its initial distance is the same for every run);
-- - the points before the end: with a CPU budget of 2 h or more, the start and each CPU hour before
--   the budget's end ("start", "1 h", ...); otherwise the start and each 18th of the budget before its
--   end, in the budget's unit ("0/18" ... "17/18"). A run counts at a point only once it has spent
--   that much; its value there is its target distance after the last harden at or under that spend;
-- - the end: each best run's current target distance (and how many of them are not done);
-- - S3: a success (the successes table) whose target distance, rounded to the centimetre, is at
--   least fig4_layout.far_target_cm (300: 3.0 m, the paper's trial 7's start).
-- Readers list trials by initial distance (then trial), whatever the config's order: a grown
-- campaign's appended trials may lie between its own.
--
-- The runs it is made of are the view fig4_runs: every run. A reader may replace it by a subset of
-- the runs table's rows (`chainlab dashboard` draws one variant's figure at a time:
-- CREATE TEMP VIEW fig4_runs AS SELECT * FROM runs WHERE variant = V, after this file).

DROP VIEW IF EXISTS temp.fig4_cells;
DROP VIEW IF EXISTS temp.fig4_values;
DROP VIEW IF EXISTS temp.fig4_groups;
DROP VIEW IF EXISTS temp.fig4_best_runs;
DROP VIEW IF EXISTS temp.fig4_ranked_runs;
DROP VIEW IF EXISTS temp.fig4_points;
DROP VIEW IF EXISTS temp.fig4_layout;
DROP VIEW IF EXISTS temp.fig4_runs;

-- The runs of the figure: every run (see above).
CREATE TEMP VIEW fig4_runs AS SELECT * FROM runs;

-- One row: the fraction of runs kept, S3's distance, whether the points are hourly, how many points
-- lie before the end (the end is point `points`), and the budget they divide.
CREATE TEMP VIEW fig4_layout AS
SELECT 0.3 AS best_fraction,  -- the paper's 30 of 100
       300 AS far_target_cm,  -- S3: a success at a target this far (whole cm) or further: 3.0 m
       (budget_unit = 'cpu_seconds' AND budget_per_run >= 7200.0) AS hourly,
       CASE WHEN budget_unit = 'cpu_seconds' AND budget_per_run >= 7200.0
            THEN CAST(ceil(budget_per_run / 3600.0) AS INTEGER) ELSE 18 END AS points,
       budget_unit, budget_per_run
FROM campaign WHERE id = 1;

-- Every point, 0 .. points (the end), with its label.
CREATE TEMP VIEW fig4_points AS
WITH RECURSIVE k(point) AS (
  SELECT 0 UNION ALL SELECT k.point + 1 FROM k, fig4_layout l WHERE k.point < l.points
)
SELECT k.point,
       CASE WHEN k.point = l.points THEN 'end'
            WHEN l.hourly THEN (CASE k.point WHEN 0 THEN 'start' ELSE k.point || ' h' END)
            ELSE k.point || '/18' END AS label
FROM k, fig4_layout l;

-- Every run of the figure ranked in its group (rank 1: the best), with the group's size, whether it is
-- one of the group's best runs, and the plan's measures: P (target_distance, m), G (gained, m), both
-- also in whole cm (target_cm, gained_cm: equal distances are equal numbers, for the rank tests), and
-- S3 (far_success: 1 if any of its far_successes, the successes at far_target_cm or further).
CREATE TEMP VIEW fig4_ranked_runs AS
SELECT ranked.regime, ranked.trial, ranked.initial_distance, ranked.run_id, ranked.rank, ranked.group_runs,
       ranked.rank <= max(1, CAST(floor(l.best_fraction * ranked.group_runs + 0.5) AS INTEGER)) AS best,
       ranked.status, ranked.target_distance, ranked.target_distance - ranked.initial_distance AS gained,
       CAST(round(ranked.target_distance * 100) AS INTEGER) AS target_cm,
       CAST(round(ranked.target_distance * 100) AS INTEGER) - CAST(round(ranked.initial_distance * 100) AS INTEGER)
         AS gained_cm,
       (SELECT count(*) FROM successes s
        WHERE s.run_id = ranked.run_id AND round(s.target_distance * 100) >= l.far_target_cm) AS far_successes,
       EXISTS (SELECT 1 FROM successes s
               WHERE s.run_id = ranked.run_id AND round(s.target_distance * 100) >= l.far_target_cm) AS far_success
FROM (SELECT regime, trial, initial_distance, run_id, target_distance, status,
             ROW_NUMBER() OVER (PARTITION BY regime, trial ORDER BY target_distance DESC, run_id) AS rank,
             COUNT(*) OVER (PARTITION BY regime, trial) AS group_runs
      FROM fig4_runs) ranked, fig4_layout l;

-- The best runs of each regime x trial group, best first (rank 1), with the group's size.
CREATE TEMP VIEW fig4_best_runs AS
SELECT regime, trial, run_id, rank, group_runs, target_distance, status, initial_distance, gained
FROM fig4_ranked_runs WHERE best;

-- Per regime x trial group: its initial distance, runs, best runs, best runs not done, and the runs
-- with S3 (far_runs).
CREATE TEMP VIEW fig4_groups AS
SELECT regime, trial, min(initial_distance) AS initial_distance, count(*) AS runs, sum(best) AS best_runs,
       sum(best AND status != 'done') AS not_done, sum(far_success) AS far_runs
FROM fig4_ranked_runs GROUP BY regime, trial;

-- Each best run's performance at each point it has reached, and at the end: under P (value) and G
-- (gained: value minus the trial's initial distance).
CREATE TEMP VIEW fig4_values AS
SELECT b.regime, b.trial, b.run_id, b.rank, p.hour AS point, p.target_distance AS value,
       p.target_distance - b.initial_distance AS gained
FROM fig4_best_runs b JOIN run_performance_hourly p ON p.run_id = b.run_id, fig4_layout l
WHERE l.hourly AND p.hour < l.points
UNION ALL
SELECT b.regime, b.trial, b.run_id, b.rank, p.share AS point, p.target_distance AS value,
       p.target_distance - b.initial_distance AS gained
FROM fig4_best_runs b JOIN run_performance_by_share p ON p.run_id = b.run_id
     JOIN fig4_runs r ON r.run_id = b.run_id, fig4_layout l
WHERE NOT l.hourly AND p.share < l.points
  AND p.share * l.budget_per_run / 18.0
      <= (CASE l.budget_unit WHEN 'steps' THEN r.steps_spent ELSE r.cpu_seconds_spent END) + 1e-9
UNION ALL
SELECT b.regime, b.trial, b.run_id, b.rank, l.points AS point, b.target_distance AS value, b.gained
FROM fig4_best_runs b, fig4_layout l;

-- Fig. 4's table: per regime, trial and point, how many best runs have reached it (n), their mean
-- and the standard error of the mean under P (mean, se) and under G (gained_mean, gained_se; NULL
-- for fewer than 2 values; means NULL for none), the group's runs, best runs and initial distance,
-- and at the end how many best runs are not done. The sums run over the best runs in rank order
-- (running window sums: one addition after another, best first), so the numbers are the same bits
-- whatever order SQLite groups rows in: mean = (v1 + v2 + ...) / n,
-- se = sqrt(((v1 - mean)^2 + ...) / (n - 1) / n), and the same of g1, g2, ... under G.
CREATE TEMP VIEW fig4_cells AS
WITH running AS (
  SELECT regime, trial, point, rank, value, gained,
         count(*) OVER by_rank AS n, sum(value) OVER by_rank AS total, sum(gained) OVER by_rank AS total_gained,
         row_number() OVER (PARTITION BY regime, trial, point ORDER BY rank DESC) AS from_last
  FROM fig4_values
  WINDOW by_rank AS (PARTITION BY regime, trial, point ORDER BY rank ROWS UNBOUNDED PRECEDING)
), stats AS (
  SELECT regime, trial, point, n, total / n AS mean, total_gained / n AS gained_mean FROM running WHERE from_last = 1
), deviations AS (
  SELECT r.regime, r.trial, r.point, r.rank,
         sum((r.value - s.mean) * (r.value - s.mean)) OVER by_rank AS squares,
         sum((r.gained - s.gained_mean) * (r.gained - s.gained_mean)) OVER by_rank AS gained_squares,
         row_number() OVER (PARTITION BY r.regime, r.trial, r.point ORDER BY r.rank DESC) AS from_last
  FROM running r JOIN stats s ON s.regime = r.regime AND s.trial = r.trial AND s.point = r.point
  WINDOW by_rank AS (PARTITION BY r.regime, r.trial, r.point ORDER BY r.rank ROWS UNBOUNDED PRECEDING)
), spread AS (
  SELECT regime, trial, point, squares, gained_squares FROM deviations WHERE from_last = 1
)
SELECT g.regime, g.trial, p.point, p.label, g.runs, g.best_runs, coalesce(s.n, 0) AS n, s.mean,
       CASE WHEN s.n >= 2 THEN sqrt(d.squares / (s.n - 1) / s.n) END AS se,
       CASE WHEN p.point = l.points THEN g.not_done ELSE 0 END AS not_done,
       g.initial_distance, s.gained_mean,
       CASE WHEN s.n >= 2 THEN sqrt(d.gained_squares / (s.n - 1) / s.n) END AS gained_se
FROM fig4_groups g CROSS JOIN fig4_points p CROSS JOIN fig4_layout l
     LEFT JOIN stats s ON s.regime = g.regime AND s.trial = g.trial AND s.point = p.point
     LEFT JOIN spread d ON d.regime = g.regime AND d.trial = g.trial AND d.point = p.point;
