#!/usr/bin/env python3
"""The docs' command lines against the programs' own --help (issue 38: docs and code in step).

    docs_flags_test.py /path/to/build/cli/chainlab /path/to/source

Reads README.md, docs/*.md and deploy/**/README.md (backslash-continued lines joined) and checks:
  1. every `chainlab SUBCOMMAND ... --flag` names a subcommand of `chainlab --help` and a flag that
     `chainlab SUBCOMMAND --help` lists (the command line ends at a backtick, ` #`, `|`, `&&`, `;`,
     `$(` or the next `chainlab`);
  2. every `chainlab.sbatch ... --flag`, `chainlab-workers.sbatch ... --flag` and
     `chainlab-workers start|stop|status ... --flag` names a flag of that script's own usage
     (`--help`: the header's usage block);
  3. where a doc quotes a flag's default ("`--flag` (default N" or "`--flag` (N:" / "(N)"), N is the
     default that a subcommand's --help prints for it (`--flag INT=N`).
Prints each mismatch as FILE:LINE and exits 1 if there is one; else prints what it checked.
"""
import pathlib
import re
import subprocess
import sys

FLAG = re.compile(r"(?<![\w\-/.])(--[a-z][a-z0-9\-]*|-[a-zA-Z])(?![\w\-])")
TERMINATORS = re.compile(r"`| #|\||&&|;|\$\(")


def help_text(argv):
    done = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    return done.stdout + done.stderr


def flags_of(text):
    return set(FLAG.findall(text)) | {"-h", "--help"}


def subcommands(chainlab):
    text = help_text([chainlab, "--help"])
    names = re.findall(r"^\s{2}([a-z]+)\s{2,}", text.split("Subcommands:", 1)[-1], re.M)
    if not names:
        sys.exit(f"docs_flags_test: no subcommands in `{chainlab} --help`:\n{text}")
    return names


def logical_lines(path):
    """(line number, text) with backslash continuations joined onto their first line."""
    pending, start = "", 0
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if not pending:
            start = number
        if line.rstrip().endswith("\\"):
            pending += line.rstrip()[:-1] + " "
            continue
        yield start, pending + line
        pending = ""
    if pending:
        yield start, pending


def command_tail(text, end):
    """The part of `text` after position `end` that belongs to the command started there."""
    tail = text[end:]
    cut = TERMINATORS.search(tail)
    if cut:
        tail = tail[: cut.start()]
    nxt = re.search(r"\bchainlab(\.sbatch|-workers)?\b", tail)
    return tail[: nxt.start()] if nxt else tail


def main():
    chainlab, source = sys.argv[1], pathlib.Path(sys.argv[2])
    subs = subcommands(chainlab)
    helps = {s: help_text([chainlab, s, "--help"]) for s in subs}
    sub_flags = {s: flags_of(helps[s].split("Options:", 1)[-1]) for s in subs}
    defaults = {}  # flag -> defaults printed by any subcommand's --help
    for s in subs:
        for flag, value in re.findall(r"(--[a-z][a-z0-9\-]*) [A-Z]+(?::[^=\s]*)?=(\S+)", helps[s]):
            defaults.setdefault(flag, set()).add(value)
    scripts = {
        "chainlab.sbatch": source / "deploy/slurm/chainlab.sbatch",
        "chainlab-workers.sbatch": source / "deploy/slurm/chainlab-workers.sbatch",
        "chainlab-workers": source / "deploy/ssh/chainlab-workers",
    }
    script_flags = {name: flags_of(help_text(["bash", str(path), "--help"])) for name, path in scripts.items()}

    docs = [source / "README.md", *sorted((source / "docs").glob("*.md")), *sorted((source / "deploy").glob("**/README.md"))]
    problems, checked = [], 0
    sub_pattern = re.compile(r"\bchainlab (" + "|".join(subs) + r")\b")
    script_pattern = re.compile(r"(chainlab\.sbatch|chainlab-workers\.sbatch|chainlab-workers (?:start|stop|status))\b")
    default_pattern = re.compile(r"`(--[a-z][a-z0-9\-]*)` \((?:default )?([0-9][0-9.]*)(?=[:)\s,;])")
    for doc in docs:
        where = doc.relative_to(source)
        for number, text in logical_lines(doc):
            for match in sub_pattern.finditer(text):
                sub = match.group(1)
                for flag in FLAG.findall(command_tail(text, match.end())):
                    checked += 1
                    if flag not in sub_flags[sub]:
                        problems.append(f"{where}:{number}: `chainlab {sub}` has no {flag} (chainlab {sub} --help)")
            for match in script_pattern.finditer(text):
                name = match.group(1).split(" ")[0]
                for flag in FLAG.findall(command_tail(text, match.end())):
                    checked += 1
                    if flag not in script_flags[name]:
                        problems.append(f"{where}:{number}: {name} has no {flag} (its --help)")
            for flag, value in default_pattern.findall(text):
                if flag in defaults:
                    checked += 1
                    if value not in defaults[flag]:
                        problems.append(f"{where}:{number}: {flag}'s default is {'/'.join(sorted(defaults[flag]))}"
                                        f" (--help), the doc says {value}")
    for p in problems:
        print(p)
    if problems:
        print(f"docs_flags_test: {len(problems)} mismatch(es) between the docs and --help")
        return 1
    print(f"docs_flags_test: {checked} flags and defaults in {len(docs)} docs agree with --help of "
          f"{len(subs)} subcommands and {len(scripts)} launchers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
