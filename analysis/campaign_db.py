"""Reading a chainlab campaign database (docs/schema.md) for the analysis scripts.

Opens the SQLite file read-only and returns plain Python values; no numpy here. Every function
raises CampaignDbError, with a message naming the file and the problem, for a file that is not a
chainlab campaign database (or is one of a newer schema than this script knows).

Fig. 4's numbers are not computed here: store/fig4.sql defines them once, as TEMP views (the
dashboard reads the same file), and the fig4_* functions read those views, creating them on the
connection first (create_fig4_views). The views are made of the runs of the view fig4_runs, every
run; fig4_cells and fig4_best_runs given a variant redefine it to that variant's runs (as
`chainlab dashboard` does: store/fig4.h), so that a variant's Fig. 4 ranks and averages its own.
"""

import math
import os
import sqlite3
import tomllib
import urllib.parse

APPLICATION_ID = 0x43484C42  # "CHLB", store/store.h kApplicationId
NEWEST_SCHEMA = 6            # store/schema.h kSchemaVersion
# A success: both tips touch and D_back > this at one step (common/evaluation.h kSuccessBackDistance);
# its fitness is then above SUCCESS_FITNESS (kSuccessFitness).
SUCCESS_BACK_DISTANCE = 0.825
SUCCESS_FITNESS = 1.0 + SUCCESS_BACK_DISTANCE
# Fig. 4's views: store/fig4.sql. `chainlab report` says where it found them ($CHAINLAB_FIG4_SQL);
# run by hand, the file next to analysis/ in the source tree and when installed
# (PREFIX/share/chainlab/analysis and PREFIX/share/chainlab/store/fig4.sql).
FIG4_SQL = os.environ.get("CHAINLAB_FIG4_SQL") or os.path.normpath(
    os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "store", "fig4.sql"))


class CampaignDbError(Exception):
    """The database cannot be analysed; str() says why."""


def open_campaign(path):
    """Opens the campaign database at `path` read-only. Returns an sqlite3.Connection whose rows
    are sqlite3.Row. Raises CampaignDbError for a missing file, a file that is not SQLite, an
    SQLite database of another application, a newer schema, or a database with no campaign."""
    if not os.path.isfile(path):
        raise CampaignDbError(f"{path}: no such file")
    try:
        conn = sqlite3.connect(f"file:{urllib.parse.quote(os.path.abspath(path))}?mode=ro", uri=True)
        conn.row_factory = sqlite3.Row
        app_id = conn.execute("PRAGMA application_id").fetchone()[0]
    except sqlite3.DatabaseError as e:
        raise CampaignDbError(f"{path}: not an SQLite database ({e})") from e
    if app_id != APPLICATION_ID:
        conn.close()
        raise CampaignDbError(f"{path}: an SQLite database of another application, not a chainlab campaign")
    try:
        version = conn.execute("SELECT version FROM schema_version").fetchone()[0]
        if version > NEWEST_SCHEMA:
            raise CampaignDbError(f"{path}: schema version {version} is newer than this report knows "
                                  f"({NEWEST_SCHEMA}); use the analysis/ of the chainlab that made it")
        if conn.execute("SELECT count(*) FROM campaign").fetchone()[0] != 1:
            raise CampaignDbError(f"{path}: holds no campaign yet")
    except sqlite3.DatabaseError as e:
        raise CampaignDbError(f"{path}: not a readable chainlab database ({e})") from e
    return conn


def schema_version(conn):
    return conn.execute("SELECT version FROM schema_version").fetchone()[0]


def trial_numbers(initial_distances):
    """The trials' numbers as the paper names them when every initial distance is one of its seven
    (trial k at d = 0.5 (k - 1) m: d = 1.0 m is trial 3), else 1, 2, ... in config order; the rule of
    campaign/campaign_config.h TrialNumbers, which the dashboard and `chainlab status` use."""
    paper = [int(d / 0.5) + 1 for d in initial_distances if (d / 0.5).is_integer() and 0 <= d / 0.5 <= 6]
    return paper if len(paper) == len(initial_distances) else list(range(1, len(initial_distances) + 1))


def trial_order(initial_distances):
    """The trials (0-based positions in initial_distances) by initial distance, nearest first, ties by
    position: the order the report lists them in, whatever the config's order (a grown campaign's
    [0.0, 3.0, 1.0, 2.0] as 0.0, 1.0, 2.0, 3.0); the rule of campaign/campaign_config.h TrialOrder,
    which the dashboard and `chainlab status` use. A trial's number (trial_numbers) stays its own."""
    return sorted(range(len(initial_distances)), key=lambda t: (initial_distances[t], t))


def regime_names(regimes):
    """The regimes' names as the paper names them when each regime is a robot of its own ("I" the
    quadruped, "II" the hexapod, whatever the campaign's order), else "1", "2", ... in config order;
    the rule of campaign/campaign_config.h RegimeNames, which the dashboard and `chainlab status` use."""
    paper = {"quadruped": "I", "hexapod": "II"}
    named = [paper[m] for m in regimes if regimes.count(m) == 1 and m in paper]
    return named if len(named) == len(regimes) else [str(g + 1) for g in range(len(regimes))]


def campaign_changes(conn):
    """How the campaign changed after its creation: [(at, field, old value, new value)], oldest
    first; [] before schema 4. Growths (`chainlab grow`) and settings the master changed while it
    ran (a field of `scheduler.`: is_setting_change)."""
    if schema_version(conn) < 4:
        return []
    return [tuple(r) for r in conn.execute("SELECT at, field, old_value, new_value FROM campaign_changes ORDER BY id")]


def is_setting_change(change):
    """Whether a campaign_changes row (at, field, old, new) is a setting the master changed while the
    campaign ran (scheduler.confirm_machines going to 2), not a growth: store/store.h
    IsSettingChange."""
    return change[1].startswith("scheduler.")


def campaign(conn):
    """The campaign row as a dict, plus 'config' (the parsed TOML) and 'regimes' and
    'initial_distances' from it."""
    row = dict(conn.execute("SELECT * FROM campaign WHERE id = 1").fetchone())
    row["config"] = tomllib.loads(row["config_toml"])
    row["regimes"] = row["config"]["campaign"]["regimes"]
    row["initial_distances"] = row["config"]["campaign"]["initial_distances"]
    row["runs_per_trial"] = row["config"]["campaign"]["runs_per_trial"]
    return row


def runs(conn):
    """Every run's current state (the run_state view), in run order; `variant` is 0 in a database
    before schema 6 (which had no variants)."""
    rows = [dict(r) for r in conn.execute("SELECT * FROM run_state ORDER BY run_id")]
    for r in rows:
        r.setdefault("variant", 0)
    return rows


def variants(conn):
    """The campaign's variants (the variants table), in index order: dicts with variant (its index,
    as runs.variant), name and settings (one `key = value` line per open choice it sets, '' for none).
    A database before schema 6 has one: 0, 'default', ''."""
    if schema_version(conn) < 6:
        return [{"variant": 0, "name": "default", "settings": ""}]
    return [dict(r) for r in conn.execute("SELECT variant, name, settings FROM variants ORDER BY variant")]


def create_fig4_views(conn, path=FIG4_SQL):
    """Creates Fig. 4's TEMP views (fig4_runs, fig4_layout, fig4_points, fig4_ranked_runs,
    fig4_best_runs, fig4_groups, fig4_values, fig4_cells) on `conn` by executing the SQL file at `path` (store/fig4.sql), replacing them if
    they exist. Works on a read-only connection (TEMP views are not written to the database). Raises
    CampaignDbError naming `path` if the file is missing or unreadable, or if SQLite refuses it."""
    try:
        with open(path, encoding="utf-8") as f:
            sql = f.read()
    except OSError as e:
        raise CampaignDbError(f"{path}: cannot read Fig. 4's SQL ({e.strerror or e}); it belongs in store/ next to "
                              "analysis/ (installed: PREFIX/share/chainlab/store/fig4.sql)") from e
    try:
        conn.executescript(sql)
    except sqlite3.DatabaseError as e:
        raise CampaignDbError(f"{path}: SQLite refused Fig. 4's views ({e})") from e


def _fig4_views(conn, variant=None):
    """Creates Fig. 4's views on `conn` unless they are there already, made of every run (variant
    None) or of variant `variant`'s runs (fig4.sql's fig4_runs redefined: runs.variant, schema 6;
    before schema 6 every run is variant 0's)."""
    if conn.execute("SELECT count(*) FROM sqlite_temp_master WHERE type = 'view' AND name = 'fig4_cells'"
                    ).fetchone()[0] == 0:
        create_fig4_views(conn)
    if variant is not None and schema_version(conn) < 6:
        variant = None
    runs = "SELECT * FROM runs" + ("" if variant is None else f" WHERE variant = {int(variant)}")
    conn.executescript(f"DROP VIEW temp.fig4_runs; CREATE TEMP VIEW fig4_runs AS {runs};")


def _nan(value):
    return math.nan if value is None else value


def fig4_layout(conn):
    """Fig. 4's points (the fig4_layout and fig4_points views) as a dict: best_fraction (the share
    of each group's runs kept, 0.3), far_target_cm (S3's distance: 300, 3.0 m), hourly (True: the
    start and each CPU hour before the budget's end; False: the start and each 18th of the budget
    before its end), points (how many points lie before the end; the end is point `points`), labels
    (points + 1 of them, point order: "start", "1 h", ... or "0/18", ... "17/18", then "end"),
    budget_unit and budget_per_run."""
    _fig4_views(conn)
    fraction, far_cm, hourly, points, unit, budget = conn.execute(
        "SELECT best_fraction, far_target_cm, hourly, points, budget_unit, budget_per_run FROM fig4_layout").fetchone()
    return {"best_fraction": fraction, "far_target_cm": far_cm, "hourly": bool(hourly), "points": points,
            "budget_unit": unit, "budget_per_run": budget,
            "labels": [r[0] for r in conn.execute("SELECT label FROM fig4_points ORDER BY point")]}


def fig4_cells(conn, variant=None):
    """Fig. 4's table (the fig4_cells view) of variant `variant`'s runs (None: of every run):
    {(regime, trial): [cell, ...]}, the groups by regime and then by initial distance (whatever the
    config's order), one cell per point in point order (fig4_layout's labels), each a dict with
    label, n (how many of the group's best runs have reached the point), mean and se (their mean and
    the standard error of the mean of P, the target distance; mean nan for n = 0, se nan for n < 2),
    gained_mean and gained_se (the same of G, the distance gained: P minus the initial distance), runs
    (the group's runs), best_runs (how many of them are kept), initial_distance and not_done (at the
    end, how many of the best runs are not done; 0 elsewhere). Only groups with runs appear."""
    _fig4_views(conn, variant)
    cells = {}
    for (regime, trial, label, runs, best_runs, n, mean, se, gained_mean, gained_se, initial_distance,
         not_done) in conn.execute(
            "SELECT regime, trial, label, runs, best_runs, n, mean, se, gained_mean, gained_se, initial_distance, "
            "not_done FROM fig4_cells ORDER BY regime, initial_distance, trial, point"):
        cells.setdefault((regime, trial), []).append(
            {"label": label, "n": n, "mean": _nan(mean), "se": _nan(se), "gained_mean": _nan(gained_mean),
             "gained_se": _nan(gained_se), "runs": runs, "best_runs": best_runs, "initial_distance": initial_distance,
             "not_done": not_done})
    return cells


def fig4_best_runs(conn, variant=None):
    """The best runs of each group of variant `variant`'s runs (None: of every run; the
    fig4_best_runs view: 30 % of the group's runs, rounded half up, at least one, by current target
    distance, ties by run id): {(regime, trial): [run, ...]}, the groups by regime and then by initial
    distance, best first, each a dict with run_id, target_distance (P, its final performance, what
    the Welch t-tests compare), gained (G: P minus the initial distance), initial_distance and status.
    Only groups with runs appear."""
    _fig4_views(conn, variant)
    best = {}
    for regime, trial, run_id, target_distance, gained, initial_distance, status in conn.execute(
            "SELECT regime, trial, run_id, target_distance, gained, initial_distance, status FROM fig4_best_runs "
            "ORDER BY regime, initial_distance, trial, rank"):
        best.setdefault((regime, trial), []).append(
            {"run_id": run_id, "target_distance": target_distance, "gained": gained,
             "initial_distance": initial_distance, "status": status})
    return best


def fig4_ranked_runs(conn, variant=None):
    """Every run of variant `variant` (None: every run) with Fig. 4's measures (the fig4_ranked_runs
    view): {(regime, trial): [run, ...]}, the groups by regime and then by initial distance, best
    first (the order fig4_best_runs ranks them in), each a dict with run_id, rank (1: the best), best
    (whether it is one of the group's best runs), status, initial_distance, target_distance (P, m),
    gained (G, m), target_cm and gained_cm (the same in whole cm, the rank tests' values, so that
    equal distances are equal), far_success (S3: whether any of its successes had a target at
    fig4_layout's far_target_cm or further) and far_successes (how many). Only groups with runs
    appear."""
    _fig4_views(conn, variant)
    columns = ("run_id", "rank", "best", "status", "initial_distance", "target_distance", "gained", "target_cm",
               "gained_cm", "far_success", "far_successes")
    ranked = {}
    for row in conn.execute(f"SELECT regime, trial, {', '.join(columns)} FROM fig4_ranked_runs "
                            "ORDER BY regime, initial_distance, trial, rank"):
        run = dict(zip(columns, row[2:]))
        run["best"], run["far_success"] = bool(run["best"]), bool(run["far_success"])
        ranked.setdefault((row[0], row[1]), []).append(run)
    return ranked


def lineage(conn, run_id):
    """The run's adopted parents in order: dicts with ordinal, generation, fitness, target_distance,
    evaluation_steps, replaced (sum over the four gene groups), steps_spent, cpu_seconds_spent."""
    return [dict(r) for r in conn.execute(
        "SELECT ordinal, generation, fitness, target_distance, evaluation_steps, "
        "replaced_tau + replaced_w + replaced_theta + replaced_n AS replaced, steps_spent, cpu_seconds_spent "
        "FROM lineage WHERE run_id = ? ORDER BY ordinal", (run_id,))]


def reevaluations(conn, run_id):
    """The run's parent re-evaluations (schema 2; an empty list for a schema-1 database)."""
    if schema_version(conn) < 2:
        return []
    return [dict(r) for r in conn.execute(
        "SELECT ordinal, generation, target_distance, evaluation_steps, fitness, success, steps_spent, "
        "cpu_seconds_spent FROM reevaluations WHERE run_id = ? ORDER BY ordinal", (run_id,))]


def successes(conn, run_id):
    """The run's successes in order (without their genomes)."""
    return [dict(r) for r in conn.execute(
        "SELECT seq, target_distance, generation, evaluation_steps, fitness, first_success_step, steps_spent, "
        "cpu_seconds_spent FROM successes WHERE run_id = ? ORDER BY seq", (run_id,))]


def scaffold_events(conn, run_id):
    """The run's scaffold events in order: dicts with seq, kind ('harden' or 'ease'), generation,
    distance_before/after, steps_before/after (evaluation time), parent_fitness, steps_spent."""
    return [dict(r) for r in conn.execute(
        "SELECT seq, kind, generation, distance_before, distance_after, steps_before, steps_after, parent_fitness, "
        "steps_spent FROM scaffold_events WHERE run_id = ? ORDER BY seq", (run_id,))]


def workers_seen(conn):
    return conn.execute("SELECT count(*), coalesce(sum(evaluations), 0) FROM workers").fetchone()


def verification_counts(conn):
    """The results confirmed by two machines, self-confirmed by one machine, and applied unconfirmed,
    summed over the workers (as `chainlab status` prints them); zeros before schema 5 for the last
    two."""
    if schema_version(conn) < 5:
        return (conn.execute("SELECT coalesce(sum(results_verified), 0) FROM workers").fetchone()[0], 0, 0)
    return conn.execute("SELECT coalesce(sum(results_verified), 0), coalesce(sum(results_self_confirmed), 0), "
                        "coalesce(sum(results_unconfirmed), 0) FROM workers").fetchone()
