#!/usr/bin/env bash
# Regenerates the key tables of docs/user-guide.md from the schema (`bridgelb schema`).
set -euo pipefail
cd "$(dirname "$0")/.."
/usr/bin/python3 - <<'PY'
import subprocess
tables = subprocess.run(["./build/bridgelb", "schema"], check=True, capture_output=True, text=True).stdout
p = "docs/user-guide.md"
s = open(p, encoding="utf-8").read()
b = s.index("<!-- keys:begin -->\n") + len("<!-- keys:begin -->\n")
e = s.index("<!-- keys:end -->")
open(p, "w", encoding="utf-8").write(s[:b] + tables + s[e:])
PY
