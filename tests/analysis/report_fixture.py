"""The report tests' shared fixture and readers (test_report.py, test_report_errors.py,
test_report_variants.py, test_variant_stats.py): running a small real campaign and its report with
the chainlab of CHAINLAB_BINARY (ctest sets it; without it the tests that need it are skipped,
saying so), reading the report's tables, and the statistics written out that the tables are checked
against."""

import math
import os
import re
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SHARES = 18  # Fig. 4's points of a steps budget: shares 0/18 .. 17/18, then the end


def chainlab():
    binary = os.environ.get("CHAINLAB_BINARY")
    if not binary:
        raise unittest.SkipTest("CHAINLAB_BINARY is not set")
    return binary


def run_campaign(directory, name, toml):
    config = os.path.join(directory, name + ".toml")
    with open(config, "w") as f:
        f.write(toml)
    db = os.path.join(directory, name + ".db")
    subprocess.run([chainlab(), "run", "--db", db, "--config", config, "-j", "2", "-q"], check=True, timeout=300,
                   stdout=subprocess.DEVNULL)
    return db


def report(db, out, *extra):
    return subprocess.run([chainlab(), "report", "--db", db, "--out", out, *extra], capture_output=True, text=True,
                          timeout=300)


def open_report(cls, prefix, make_db):
    """Fixture of a report test class: a temporary folder (cls.dir), the database make_db(cls.dir)
    returns (cls.db, also opened as cls.sql), its report written (cls.out, cls.result) and read
    (cls.markdown, its tables by id as cls.tables). close_report(cls) undoes it."""
    cls.dir = tempfile.mkdtemp(prefix=prefix)
    cls.db = make_db(cls.dir)
    cls.out = os.path.join(cls.dir, "report")
    cls.result = report(cls.db, cls.out)
    cls.sql = sqlite3.connect(cls.db)
    with open(os.path.join(cls.out, "report.md")) as f:
        cls.markdown = f.read()
    cls.tables = tables(cls.markdown)


def close_report(cls):
    cls.sql.close()
    shutil.rmtree(cls.dir, ignore_errors=True)


def tables(markdown):
    """{table id: [row cells]} of the report's tables (each follows a '<!-- table: ID -->' line)."""
    result, current, lines = {}, None, markdown.splitlines()
    for line in lines:
        m = re.match(r"<!-- table: (\S+) -->", line)
        if m:
            current = m.group(1)
            result[current] = []
            continue
        if current is None:
            continue
        if not line.startswith("|"):
            current = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if all(set(c) <= {"-"} for c in cells):
            continue
        result[current].append(cells)
    return {k: v[1:] for k, v in result.items()}  # drop the header rows


def mean_se_formula(values):
    n = len(values)
    mean = sum(values) / n
    se = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1) / n) if n > 1 else math.nan
    return mean, se



def parse_mean_se(cell):
    m = re.match(r"(\S+) ± (\S+)", cell)
    return float(m.group(1)), (math.nan if m.group(2) == "n/a" else float(m.group(2)))

