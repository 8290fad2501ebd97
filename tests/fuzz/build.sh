#!/usr/bin/env bash
# Builds seamgen's libFuzzer targets with clang (Debian's clang-14; libFuzzer's
# runtime ships with it) against the engine's mesh sources and the weights
# reader, instrumented with ASan + UBSan. Not part of the CMake build or CI.
#
#   tests/fuzz/build.sh [OUT_DIR]        (default: build-fuzz/ in the repo root)
#
# The mesh readers are seamgen's own (engine/src/io/mesh_io.cc), so every
# line a target runs is instrumented.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/build-fuzz}"
mkdir -p "$out/obj"
CXX="${CXX:-clang++-14}"
flags=(-std=c++20 -g -O1 -fno-omit-frame-pointer
       -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
       -I"$root/engine/include" -I"$root/engine/src" -I"$root/weights_format/include")
jobs="${JOBS:-2}"

compile() {  # src obj
  if [[ ! -f "$2" || "$1" -nt "$2" || "$here/build.sh" -nt "$2" ]]; then
    echo "  CXX $1"
    nice -n 10 "$CXX" "${flags[@]}" -c "$1" -o "$2"
  fi
}
export -f compile
srcs=(engine/src/io/mesh_io.cc engine/src/mesh/mesh_build.cc engine/src/mesh/mesh_query.cc engine/src/mesh/triangulate.cc engine/src/io/gltf_io.cc
      engine/src/atlas/input_uvs.cc
      weights_format/src/reader.cc weights_format/src/convert.cc weights_format/src/describe.cc
      tests/fuzz/fuzz_load_obj.cc tests/fuzz/fuzz_load_ply.cc tests/fuzz/fuzz_load_off.cc
      tests/fuzz/fuzz_load_stl.cc tests/fuzz/fuzz_load_gltf.cc tests/fuzz/fuzz_weights.cc)
pids=()
for s in "${srcs[@]}"; do
  o="$out/obj/$(basename "${s%.cc}").o"
  compile "$root/$s" "$o" &
  pids+=($!)
  if (( ${#pids[@]} >= jobs )); then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p"; done

mesh_objs=("$out/obj/mesh_io.o" "$out/obj/mesh_build.o" "$out/obj/mesh_query.o" "$out/obj/triangulate.o")
weights_objs=("$out/obj/reader.o" "$out/obj/convert.o" "$out/obj/describe.o")
for fmt in obj ply off stl; do
  echo "  LD  fuzz_load_$fmt"
  nice -n 10 "$CXX" "${flags[@]}" "$out/obj/fuzz_load_$fmt.o" "${mesh_objs[@]}" -o "$out/fuzz_load_$fmt"
done
echo "  LD  fuzz_load_gltf"
nice -n 10 "$CXX" "${flags[@]}" "$out/obj/fuzz_load_gltf.o" "$out/obj/gltf_io.o" "$out/obj/input_uvs.o" "${mesh_objs[@]}" -o "$out/fuzz_load_gltf"
echo "  LD  fuzz_weights"
nice -n 10 "$CXX" "${flags[@]}" "$out/obj/fuzz_weights.o" "${weights_objs[@]}" -o "$out/fuzz_weights"
echo "built in $out"
