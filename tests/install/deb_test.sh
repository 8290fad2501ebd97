#!/usr/bin/env bash
# The Debian package end to end, without installing it on this machine:
# `cpack -G DEB` into a temporary folder, its control fields (a Depends entry
# for every shared library the binary and libseamgen need), its contents
# unpacked with `dpkg-deb -x`, and the unpacked `seamgen` run: --version, a
# `cut` of the bundled capsule, and its man page.
#   bash deb_test.sh BUILD_DIR SOURCE_DIR CPACK VERSION MAN(0|1) PYTHON(0|1)
set -euo pipefail
build=$1 src=$2 cpack=$3 version=$4 want_man=$5 want_python=$6

tmp=$(mktemp -d "${TMPDIR:-/tmp}/seamgen-deb.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "deb_test: $*" >&2; exit 1; }

# The package, built from what the build folder already holds.
if ! "$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1; then
  cat "$tmp/cpack.log" >&2
  fail "cpack -G DEB failed"
fi
shopt -s nullglob
debs=("$tmp"/pkg/seamgen_*.deb)
shopt -u nullglob
((${#debs[@]} == 1)) || fail "expected one seamgen_*.deb, cpack wrote: $(ls "$tmp/pkg")"
deb=${debs[0]}
echo "package: $(basename "$deb") ($(stat -c %s "$deb") bytes)"

# Control fields.
dpkg-deb -I "$deb" >"$tmp/info"
grep -q '^ Depends: ' "$tmp/info" || { cat "$tmp/info" >&2; fail "dpkg-deb -I lists no Depends"; }
[[ $(dpkg-deb -f "$deb" Package) == seamgen ]] || fail "Package is not seamgen"
[[ $(dpkg-deb -f "$deb" Version) == "$version" ]] || fail "Version is not $version"
[[ -n $(dpkg-deb -f "$deb" Maintainer) ]] || fail "no Maintainer"
[[ $(dpkg-deb -f "$deb" Description) == *"low-poly meshes"* ]] || fail "Description does not describe seamgen"
# Installed-Size (KiB) against the sum of the package's file sizes: within 5%.
installed=$(dpkg-deb -f "$deb" Installed-Size)
files_kib=$(dpkg-deb -c "$deb" | awk '{s += $3} END {printf "%d", s / 1024}')
echo "Installed-Size: $installed KiB (files: $files_kib KiB)"
((installed * 100 >= files_kib * 95 && installed * 100 <= files_kib * 105)) ||
  fail "Installed-Size $installed KiB is not the files' $files_kib KiB"
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
# Package names in Depends, alternatives included.
depends_names=" $(tr ',|' '\n\n' <<<"$depends" | sed 's/(.*//; s/:.*//; s/[[:space:]]//g' | tr '\n' ' ') "

# Everything lies under /usr.
if dpkg-deb -c "$deb" | awk '{print $6}' | grep -v '^\./$' | grep -v '^\./usr/' >"$tmp/outside"; then
  cat "$tmp/outside" >&2
  fail "files outside /usr"
fi

# Contents.
root=$tmp/root
dpkg-deb -x "$deb" "$root"
usr=$root/usr
bin=$usr/bin/seamgen
[[ -x $bin ]] || fail "no usr/bin/seamgen"
lib=$(find "$usr" -name 'libseamgen.so.*.*.*' -type f)
[[ -n $lib && -f $lib ]] || fail "no libseamgen.so.X.Y.Z"
libdir=$(dirname "$lib")
[[ -L $libdir/libseamgen.so ]] || fail "no libseamgen.so development link"
for h in seamgen.h seamgen_c.h seamgen_io.h; do
  [[ -f $usr/include/seamgen/$h ]] || fail "no usr/include/seamgen/$h"
done
for f in seamgenConfig.cmake seamgenConfigVersion.cmake seamgenTargets.cmake; do
  [[ -f $libdir/cmake/seamgen/$f ]] || fail "no $f in ${libdir#"$root"}/cmake/seamgen"
done
if ((want_python)); then
  [[ -d $usr/lib/python3/dist-packages/seamgen ]] || fail "no usr/lib/python3/dist-packages/seamgen"
fi

# The unpacked binary finds libseamgen in the unpacked tree if it needs it
# (it links the public API statically, so normally it does not).
if objdump -p "$bin" | awk '$1 == "NEEDED" {print $2}' | grep -q '^libseamgen\.so'; then
  export LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  echo "seamgen links libseamgen: LD_LIBRARY_PATH=$libdir"
fi

# Every shared library the binary and the library need directly comes from
# a package named in Depends (libseamgen itself from this one).
owner() {  # the Debian package holding a library file (bookworm's dpkg
           # database has some under /lib, some under /usr/lib)
  local p real out
  real=$(readlink -f "$1")
  for p in "$1" "$real" "${1#/usr}" "/usr${1#/usr}" "${real#/usr}" "/usr${real#/usr}"; do
    if out=$(dpkg -S "$p" 2>/dev/null); then
      sed -n '1s/[:,].*//p' <<<"$out"
      return 0
    fi
  done
  return 1
}
for elf in "$bin" "$lib"; do
  ldd "$elf" >"$tmp/ldd"
  if grep -q 'not found' "$tmp/ldd"; then
    cat "$tmp/ldd" >&2
    fail "${elf#"$root"}: a shared library is not found"
  fi
  for so in $(objdump -p "$elf" | awk '$1 == "NEEDED" {print $2}'); do
    [[ $so == libseamgen.so* ]] && continue
    # "libx.so.1 => /path (addr)", or "/path/ld-linux-x86-64.so.2 (addr)"
    path=$(awk -v so="$so" '$1 == so && $2 == "=>" {print $3; exit}
      {n = split($1, a, "/")} n > 1 && a[n] == so {print $1; exit}' "$tmp/ldd")
    [[ -n $path ]] || fail "${elf#"$root"}: ldd does not resolve $so"
    pkg=$(owner "$path") || fail "${elf#"$root"}: $so ($path) belongs to no Debian package"
    [[ $depends_names == *" $pkg "* ]] || fail "${elf#"$root"} needs $so from $pkg, not in Depends: $depends"
  done
done

# The unpacked binary runs.
out=$("$bin" --version)
[[ $out == "seamgen $version"* ]] || fail "seamgen --version: $out"
echo "$out"
mkdir "$tmp/out"
"$bin" cut "$src/apps/examples/capsule.obj" -o "$tmp/out/capsule_uv.obj" \
  --report "$tmp/out/capsule_report.json" -q
grep -q '^vt ' "$tmp/out/capsule_uv.obj" || fail "seamgen cut wrote no UVs"
[[ -s $tmp/out/capsule_report.json ]] || fail "seamgen cut wrote no report"
echo "seamgen cut: $(grep -c '^vt ' "$tmp/out/capsule_uv.obj") UVs"

# The man pages: seamgen.1 names the subcommands, each has its own page.
if ((want_man)); then
  man1=$usr/share/man/man1
  page=$man1/seamgen.1.gz
  [[ -f $page ]] || fail "no usr/share/man/man1/seamgen.1.gz"
  for sub in cut batch eval seams info; do
    [[ -f $man1/seamgen-$sub.1.gz ]] || fail "no usr/share/man/man1/seamgen-$sub.1.gz"
  done
  if command -v man >/dev/null; then
    text=$(MANWIDTH=80 MANPAGER=cat PAGER=cat man -l "$page" 2>/dev/null)
    how="man -l"
  elif command -v groff >/dev/null; then
    text=$(zcat "$page" | groff -man -Tutf8 -P -cbou 2>/dev/null)
    how="groff"
  else
    text=$(zcat "$page")
    how="zcat (neither man nor groff installed)"
  fi
  grep -qw cut <<<"$text" || fail "$how: seamgen.1 does not mention cut"
  grep -qw 'seamgen-cut' <<<"$text" || fail "$how: seamgen.1 does not point to seamgen-cut(1)"
  echo "man pages: $(cd "$man1" && echo *) ($how)"
else
  echo "man pages: not built (no help2man at configure time)"
fi
echo "deb_test: ok"
