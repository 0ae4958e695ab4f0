"""Reading a chainlab campaign database (docs/schema.md) for the analysis scripts.

Opens the SQLite file read-only and returns plain Python values; no numpy here. Every function
raises CampaignDbError, with a message naming the file and the problem, for a file that is not a
chainlab campaign database (or is one of a newer schema than this script knows).
"""

import os
import sqlite3
import tomllib
import urllib.parse

APPLICATION_ID = 0x43484C42  # "CHLB", master/store.h kApplicationId
NEWEST_SCHEMA = 3            # master/schema.h kSchemaVersion
SHARES = 18                  # run_performance_by_share: points 0..18 of the budget (the paper's 18 hours)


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
    """Every run's current state (the run_state view), in run order."""
    return [dict(r) for r in conn.execute("SELECT * FROM run_state ORDER BY run_id")]


def performance(conn, points):
    """Each run's performance (target distance, m) at each point of the budget: {run_id: [d0, d1, ...]}.
    points "cpu_seconds": the start and each CPU hour the run has spent (run_performance_hourly);
    "shares": the 19 shares k/18 of the budget, in the budget's unit (run_performance_by_share)."""
    if points == "cpu_seconds":
        query = "SELECT run_id, hour AS point, target_distance FROM run_performance_hourly ORDER BY run_id, hour"
    else:
        query = "SELECT run_id, share AS point, target_distance FROM run_performance_by_share ORDER BY run_id, share"
    result = {}
    for r in conn.execute(query):
        result.setdefault(r["run_id"], []).append(r["target_distance"])
    return result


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


def workers_seen(conn):
    return conn.execute("SELECT count(*), coalesce(sum(evaluations), 0) FROM workers").fetchone()
