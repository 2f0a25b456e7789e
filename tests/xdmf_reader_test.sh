#!/usr/bin/env bash
# run.xdmf as ParaView opens it (tools/check-xdmf under pvpython): the default reader
# (Xdmf3ReaderS) and the legacy one both show every frame's time, n points and n vertex
# cells, and every field, component, vector and region mask equal to run.h5's values; a
# frame holding x is drawn on the current positions. Skipped (77) without pvpython
# (Debian: python3-paraview, which tools/setup installs).
set -uo pipefail
: "${HTMSPH:?}" "${SRC:?}"
if ! command -v pvpython >/dev/null 2>&1; then
  echo "pvpython not found (Debian: python3-paraview): skipped"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failed=0
check() {  # name, then the htmsph run arguments
  local name=$1
  shift
  if ! "$HTMSPH" run "$@" --out "$work/$name" --quiet --threads 2 >"$work/$name.log" 2>&1; then
    echo "FAIL $name: the run failed"; cat "$work/$name.log"; failed=1; return
  fi
  if pvpython "$SRC/tools/check-xdmf" "$work/$name" >"$work/$name.check" 2>&1; then
    echo "ok   $name"; sed 's/^/       /' "$work/$name.check"
  else
    echo "FAIL $name"; cat "$work/$name.check"; failed=1
  fi
}
# mechanics and heat: u, v (vectors and components), sigma, T, the deformed geometry x
check block "$SRC/tests/data/small_block.toml" --set 'output.fields=["u","v","sigma","T","x"]'
# fracture: D, and the regions of a bar's grips
check bar "$SRC/scenarios/uniaxial_tension.toml" --set 'discretisation.spacing="2 mm"' \
  --set 'output.fields=["u","sigma","D"]'
# seepage: p, vw, kappa on a hexagonal lattice with a hole
check seepage "$SRC/scenarios/validation/seepage_radial.toml" --set 'output.fields=["p","vw","kappa"]'

# a damaged run.xdmf (the vertex connectivity dropped, as before it was written) fails the check
cp -r "$work/block" "$work/broken"
sed -i 's|<DataItem Dimensions="200" NumberType="UInt" Precision="4" Format="HDF">run.h5:/particles/vertex</DataItem>||' "$work/broken/run.xdmf"
if pvpython "$SRC/tools/check-xdmf" "$work/broken" >"$work/broken.check" 2>&1; then
  echo "FAIL the check passes a run.xdmf without the vertex connectivity"; failed=1
elif grep -q "200 points and 0 cells" "$work/broken.check"; then
  echo "ok   a run.xdmf without the vertex connectivity fails: no cells in Xdmf3"
else
  echo "FAIL unexpected message for a run.xdmf without connectivity"; cat "$work/broken.check"; failed=1
fi
exit $failed
