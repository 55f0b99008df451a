# Sourced by the study scripts (tools/study_*.sh): the repository root ROOT, the project's
# environment and Python PY, the output folder OUT and a runner for billet runs.
#   study_init "${1:-}" results/NAME   OUT = the script's first argument, else ROOT/results/NAME
#   run NAME ARGS...                    one `gsph run billet ARGS` into OUT/NAME (log OUT/NAME.txt),
#                                       skipped when OUT/NAME/summary.json exists (resumable)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/.venv/gsph-env.sh"
PY="$ROOT/.venv/bin/python"

study_init() {
  OUT="${1:-$ROOT/$2}"
  mkdir -p "$OUT"
}

run() {
  local name=$1
  shift
  [[ -f $OUT/$name/summary.json ]] && return 0
  (cd "$ROOT" && "$PY" -m gsph run billet "$@" --out "$OUT/$name" > "$OUT/$name.txt" 2>&1)
}
