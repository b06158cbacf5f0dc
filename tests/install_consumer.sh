#!/usr/bin/env bash
# The install tree works for another CMake project: install the build, then
# configure, build and run tests/consumer against it with find_package(wingrock).
set -eu
cmake="$1"; build="$2"; consumer="$3"; work="$4"; link_flags="${5:-}"
rm -rf "$work"; mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" > "$work/install.log"
find "$work/prefix" -name wingrockConfig.cmake | grep -q . || { echo "FAIL: no wingrockConfig.cmake installed"; exit 1; }
"$cmake" -S "$consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXE_LINKER_FLAGS="$link_flags" > "$work/configure.log" \
  || { cat "$work/configure.log"; exit 1; }
"$cmake" --build "$work/build" > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
"$work/build/consumer"
