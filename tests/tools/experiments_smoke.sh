#!/usr/bin/env bash
# Smoke version of the paper's experiments: fleet_experiments on one game, one
# seed, every method, one delta and N <= 2, into a scratch copy of a document
# with the five generated regions (the lifelong one: 6 robots for 2 minutes). Checks the tables and plots it must produce.
set -euo pipefail
exe=$1 scenarios=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# A document without the regions is refused before any run, naming the region.
echo "no regions here" > "$work/bare.md"
if "$exe" --doc "$work/bare.md" --figures "$work/fig" --scenarios-dir "$scenarios" 2> "$work/err.txt"; then
  echo "experiments_smoke: a document without regions was accepted"; exit 1
fi
grep -q "generated region 'table1'" "$work/err.txt" || { cat "$work/err.txt"; exit 1; }
[ ! -e "$work/fig" ] || { echo "experiments_smoke: ran although the document was unusable"; exit 1; }

for part in table1 delta_sweep scalability scalability_dense lifelong; do
  printf 'prose\n<!-- BEGIN GENERATED %s -->\nstale\n<!-- END GENERATED %s -->\n' "$part" "$part"
done > "$work/doc.md"
"$exe" --doc "$work/doc.md" --figures "$work/fig" --scenarios-dir "$scenarios" --games doorway \
  --seeds 1 --deltas 1.0 --max-agents 2 --lifelong-sizes 6 --lifelong-loads 0.05 --lifelong-minutes 2 \
  --jobs 2 --json "$work/raw.json" > "$work/out.txt"
fail() { echo "experiments_smoke: $*"; cat "$work/doc.md"; exit 1; }
grep -q stale "$work/doc.md" && fail "a generated region was not replaced"
[ "$(grep -c '^prose$' "$work/doc.md")" = 5 ] || fail "prose outside the regions was lost"
for method in sbc orca nhttc spgp spgp_yield; do
  grep -q "^| doorway | $method | " "$work/doc.md" || fail "Table I lacks doorway/$method"
done
grep -q '^| doorway | spgp | 100 ± 0 | 100 |' "$work/doc.md" || fail "SPGP did not solve the doorway"
grep -q '^| doorway | spgp_yield | 100 ± 0 | - |' "$work/doc.md" || fail "the SPGP that gives way did not solve the doorway"
grep -q '^| 1.00 | ' "$work/doc.md" || fail "delta sweep row missing"
[ "$(grep -c '^| doorway | 8 | 2 (the whole grid) |' "$work/doc.md")" = 2 ] || fail "a scalability summary is missing"
sed -n '/BEGIN GENERATED scalability_dense/,/END GENERATED scalability_dense/p' "$work/doc.md" | grep -q -- '--layout dense' \
  || fail "the dense search does not say its layout"
for method in spgp orca; do
  grep -q "^| 6 | 0.05 | $method | [0-9]* | [0-9]* | .* | 0 | " "$work/doc.md" || fail "lifelong row 6/0.05/$method missing (or a collision)"
done
for svg in delta_sweep scalability scalability_dense lifelong_throughput lifelong_latency; do
  f="$work/fig/$svg.svg"
  [ -s "$f" ] && head -c 5 "$f" | grep -q '<?xml' && tail -n 1 "$f" | grep -q '</svg>' \
    || fail "$svg.svg missing or not a complete SVG"
  grep -q 'class="series"' "$f" || fail "$svg.svg has no data series"
done
[ "$(grep -o '"seed":' "$work/raw.json" | wc -l)" = 10 ] || fail "raw JSON does not hold the 10 runs"
echo "experiments_smoke: ok"
