"""The report's markdown: numbers as text and tables the tests can find (report.py and
report_comparison.py write with these)."""

import math


def fmt(value, digits=4):
    """`value` with `digits` decimals; 'n/a' for None or NaN."""
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def fmt_p(p):
    """A p-value with 4 significant digits; 'n/a' for None."""
    return "n/a" if p is None else f"{p:.4g}"


def table(lines, table_id, header, rows):
    """Appends a markdown table to `lines`, preceded by an id comment (the tests find tables by it),
    then an empty line."""
    lines.append(f"<!-- table: {table_id} -->")
    lines.append("| " + " | ".join(header) + " |")
    lines.append("|" + "---|" * len(header))
    for row in rows:
        lines.append("| " + " | ".join(str(c) for c in row) + " |")
    lines.append("")
