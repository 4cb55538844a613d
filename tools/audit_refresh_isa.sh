#!/usr/bin/env bash
# Audits the vector builds of the pore-network refresh for instructions whose results could
# differ from the scalar IEEE operations, which would break the determinism contract's "any
# instruction set gives the same bytes" (README, ARCHITECTURE.md). Every build must use only IEEE add, sub,
# mul, div, sqrt, compares, min/max, blends, moves, shuffles and integer ops.
#
# Usage: tools/audit_refresh_isa.sh [BINARY]   (default: builds the delaunay bench)
# Exit status 1 and the offending lines if a build uses a fused multiply-add, an approximate
# reciprocal or square root, or an AVX-512 range/fix-up/exponent/scale/reduce instruction.
set -euo pipefail
bin=${1:-}
if [[ -z $bin ]]; then
  bin=$(cargo bench --bench delaunay --no-run --message-format=json 2>/dev/null |
    sed -n 's/.*"executable":"\([^"]*\)".*/\1/p' | tail -1)
fi
[[ -x $bin ]] || { echo "no executable: '$bin'" >&2; exit 2; }
bad='vfmadd|vfmsub|vfnmadd|vfnmsub|vrcp14|vrcp28|vrsqrt14|vrsqrt28|vrcpps|vrsqrtps|vrangep|vrangesd|vfixupimm|vgetexp|vgetmant|vscalef|vreduce|vexp2'
status=0
for f in refresh_baseline refresh_avx2 refresh_avx512; do
  body=$(objdump -d --no-show-raw-insn "$bin" |
    awk -v f="$f" '$0 ~ ("<_ZN.*" f ".*>:$") {p=1; next} p && /^$/ {p=0} p')
  n=$(printf '%s\n' "$body" | grep -c . || true)
  if [[ $n -eq 0 ]]; then
    echo "$f: not found in $bin" >&2
    status=1
    continue
  fi
  hits=$(printf '%s\n' "$body" | grep -E "$bad" || true)
  if [[ -n $hits ]]; then
    echo "$f: $n lines, non-IEEE-equivalent instructions:"
    printf '%s\n' "$hits" | head -20
    status=1
  else
    echo "$f: $n lines, only IEEE-equivalent instructions"
  fi
done
exit $status
