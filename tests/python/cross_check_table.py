#!/usr/bin/env python3
"""Prints the cross-check table of docs/cross-checks.md from the suite's JSON
(out/cross-checks.json, written by every pytest run of tests/python):

    .venv/bin/python tests/python/cross_check_table.py [out/cross-checks.json]
"""
import json
import sys
from pathlib import Path

path = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "out" / "cross-checks.json")
rows = json.loads(path.read_text())
print("| check | what is compared | points | tolerance | measured max error | metric |")
print("|---|---|---:|---:|---:|---|")
for r in rows:
    ok = "" if r["passed"] else " **(fails)**"
    print(f"| {r['check']} | {r['compared']} | {r['points']} | {r['tolerance']:.0e} | {r['max_error']:.2e}{ok} | {r['metric']} |")
