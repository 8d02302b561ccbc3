#!/usr/bin/env bash
# out_of_tree.sh BUILD_DIR EXAMPLE_DIR WORK_DIR CMAKE MAKE_PROGRAM GENERATOR CXX
# Installs BUILD_DIR into WORK_DIR/prefix, configures and builds EXAMPLE_DIR
# against it (nothing of the source tree on the include path), and runs the
# installed semap to list and load the example plugin.
set -euo pipefail
build=$1 example=$2 work=$3 cmake=$4 make=$5 generator=$6 cxx=$7
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix

echo "== install $build into $prefix"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log"
for f in bin/semap bin/semap-manifest include/semap/plugin/descriptor.hpp include/semap/core/version.hpp; do
  [ -e "$prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
config=$(find "$prefix" -name semapConfig.cmake | head -1)
[ -n "$config" ] || { echo "no semapConfig.cmake installed"; exit 1; }
ls "$prefix"/lib*/libsemap.so* >/dev/null || { echo "libsemap not installed"; exit 1; }

echo "== configure and build $example out of tree"
"$cmake" -S "$example" -B "$work/build" -G "$generator" -DCMAKE_MAKE_PROGRAM="$make" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" ||
  { cat "$work/configure.log"; exit 1; }
"$cmake" --build "$work/build" >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
plugin=$work/build/plugins/libsemap-blind.so
[ -f "$plugin" ] || { echo "not built: $plugin"; cat "$work/build.log"; exit 1; }
[ -f "${plugin%.so}.json" ] || { echo "no manifest beside $plugin"; exit 1; }

echo "== the installed semap lists and loads it"
out=$(SEMAP_PLUGIN_PATH=$work/build/plugins "$prefix/bin/semap" plugins --category solver --check)
echo "$out"
grep -q "^solver blind 1.0" <<<"$out" || { echo "blind not listed"; exit 1; }
grep -A3 "^solver blind" <<<"$out" | grep -q "load check:   ok (loaded)" || { echo "blind not loaded"; exit 1; }
grep -q "epsilon" <<<"$out" || { echo "its parameter is not listed"; exit 1; }

echo "== the plugin installs into its own prefix"
"$cmake" --install "$work/build" --prefix "$work/plugin-prefix" >/dev/null
find "$work/plugin-prefix" -name libsemap-blind.so | grep -q . || { echo "plugin not installed"; exit 1; }
echo "sdk test: ok"
