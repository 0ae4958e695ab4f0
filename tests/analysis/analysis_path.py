"""The analysis tests' one path helper: importing it puts the repository's analysis/ first on
sys.path, so that a test imports the modules it tests (campaign_db, plateau, ...) by name, whether
ctest runs it or a person does (`python3 -m unittest discover -s tests/analysis -p 'test_X.py'`).

ROOT is the repository, ANALYSIS its analysis/ folder (the scripts a test runs as programs)."""

import os
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
ANALYSIS = os.path.join(ROOT, "analysis")
if ANALYSIS not in sys.path:
    sys.path.insert(0, ANALYSIS)
