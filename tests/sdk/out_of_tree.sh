#!/usr/bin/env bash
# out_of_tree.sh BUILD_DIR EXAMPLE_DIR WORK_DIR CMAKE MAKE_PROGRAM GENERATOR CXX
# Installs BUILD_DIR into WORK_DIR/prefix, configures and builds EXAMPLE_DIR
# against it (nothing of the source tree on the include path), runs the
# installed semap to list, load and use the example plugins (a solver, an
# inference backend, a partitioner), and the installed conformance suites on
# them.
set -euo pipefail
build=$1 example=$2 work=$3 cmake=$4 make=$5 generator=$6 cxx=$7
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix

echo "== install $build into $prefix"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log"
for f in bin/semap bin/semap-manifest bin/semap-conformance include/semap/plugin/descriptor.hpp include/semap/core/version.hpp; do
  [ -e "$prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
config=$(find "$prefix" -name semapConfig.cmake | head -1)
[ -n "$config" ] || { echo "no semapConfig.cmake installed"; exit 1; }
ls "$prefix"/lib*/libsemap.so* >/dev/null || { echo "libsemap not installed"; exit 1; }

echo "== configure and build $example out of tree"
# no CMAKE_BUILD_TYPE, as the guide's commands: the package config makes it Release
"$cmake" -S "$example" -B "$work/build" -G "$generator" -DCMAKE_MAKE_PROGRAM="$make" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" >"$work/configure.log" ||
  { cat "$work/configure.log"; exit 1; }
if [ "$generator" != "Ninja Multi-Config" ] && [[ "$generator" != Visual* ]] && [ "$generator" != Xcode ]; then
  grep -q "semap: no CMAKE_BUILD_TYPE given; building the plugins as Release" "$work/configure.log" ||
    { cat "$work/configure.log"; echo "no message about the default build type"; exit 1; }
  grep -q "^CMAKE_BUILD_TYPE:STRING=Release$" "$work/build/CMakeCache.txt" ||
    { grep CMAKE_BUILD_TYPE "$work/build/CMakeCache.txt"; echo "the plugins are not built as Release"; exit 1; }
fi
"$cmake" --build "$work/build" >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
for name in blind enumerate per-placement; do
  plugin=$work/build/plugins/libsemap-$name.so
  [ -f "$plugin" ] || { echo "not built: $plugin"; cat "$work/build.log"; exit 1; }
  [ -f "${plugin%.so}.json" ] || { echo "no manifest beside $plugin"; exit 1; }
done

echo "== the installed semap lists and loads it"
out=$(SEMAP_PLUGIN_PATH=$work/build/plugins "$prefix/bin/semap" plugins --category solver --check)
echo "$out"
grep -q "^solver blind 1.0" <<<"$out" || { echo "blind not listed"; exit 1; }
grep -A3 "^solver blind" <<<"$out" | grep -q "load check:   ok (loaded)" || { echo "blind not loaded"; exit 1; }
grep -q "epsilon" <<<"$out" || { echo "its parameter is not listed"; exit 1; }
out=$(SEMAP_PLUGIN_PATH=$work/build/plugins "$prefix/bin/semap" plugins --check)
grep -A3 "^inference enumerate 1.0" <<<"$out" | grep -q "load check:   ok (loaded)" || { echo "$out"; echo "enumerate not loaded"; exit 1; }
grep -A3 "^partitioner per-placement 1.0" <<<"$out" | grep -q "load check:   ok (loaded)" || { echo "$out"; echo "per-placement not loaded"; exit 1; }

echo "== the installed semap uses them"
export SEMAP_PLUGIN_PATH=$work/build/plugins
program=$work/coin.pl
printf '0.3::a.\n0.6::b.\nc :- a.\nc :- b.\nquery(c).\nevidence(b, false).\n' >"$program"
out=$("$prefix/bin/semap" prob "$program" --backend enumerate)
echo "$out"
[ "$out" = "$(printf 'c:\t0.3')" ] || { echo "enumerate: wrong marginal"; exit 1; }
model=$work/two.pomdp
printf 'discount: 0.9\nvalues: reward\nstates: 2\nactions: 2\nobservations: 1\nT: *\nidentity\nO: *\nuniform\nR: 0 : * : * : * 1\nR: 1 : * : * : * 0\n' >"$model"
"$prefix/bin/semap" --set solver.epsilon=1e-9 solve "$model" --solver blind --json | grep -q '"status":"converged"' ||
  { echo "blind did not solve"; exit 1; }
if "$prefix/bin/semap" --set solver.epsilon=-1 solve "$model" --solver blind 2>"$work/bad.log"; then
  echo "a negative epsilon was accepted"; exit 1
fi
grep -q "parameter 'epsilon' = -1.0 is out of range" "$work/bad.log" || { cat "$work/bad.log"; exit 1; }
world=$(dirname "$example")/apartment/static.world
out=$("$prefix/bin/semap" --set partitioner.prefix=p_ stats "$world" --partitioner per-placement)
grep -q "^p_kitchen_table " <<<"$out" || { echo "$out"; echo "per-placement did not partition"; exit 1; }

echo "== the installed conformance suites pass on them, as the project's own test"
# the example's add_test runs \${SEMAP_CONFORMANCE_PROGRAM}, which the package
# config sets (it pointed at /usr/bin until 2026-12-25: a dependency's config
# had reset PACKAGE_PREFIX_DIR); ctest -V prints each test's output
grep -q "\"$prefix/bin/semap-conformance\"" "$work/build/CTestTestfile.cmake" ||
  { cat "$work/build/CTestTestfile.cmake"; echo "SEMAP_CONFORMANCE_PROGRAM is not the installed program"; exit 1; }
"$(dirname "$cmake")/ctest" --test-dir "$work/build" -V >"$work/conformance.log" 2>&1 ||
  { cat "$work/conformance.log"; exit 1; }
for suite in SolverConformance InferenceConformance PartitionerConformance; do
  grep -q "OK \] Plugins/$suite\." "$work/conformance.log" || { cat "$work/conformance.log"; echo "$suite did not run"; exit 1; }
done
unset SEMAP_PLUGIN_PATH

echo "== the plugin installs into its own prefix"
"$cmake" --install "$work/build" --prefix "$work/plugin-prefix" >/dev/null
for name in blind enumerate per-placement; do
  find "$work/plugin-prefix" -name "libsemap-$name.so" | grep -q . || { echo "plugin $name not installed"; exit 1; }
  find "$work/plugin-prefix" -name "libsemap-$name.json" | grep -q . || { echo "manifest of $name not installed"; exit 1; }
done
echo "sdk test: ok"
