#!/bin/sh
# pkgconfig.sh PREFIX WORKDIR SOURCE [EXTRA_CFLAGS...]: builds SOURCE with
# `cc $(pkg-config --cflags --libs symdyn)` against the package installed in
# PREFIX and runs it.
set -eu
prefix=$1; work=$2; src=$3; shift 3
PKG_CONFIG_PATH=$(find "$prefix" -type d -name pkgconfig | head -n 1)
export PKG_CONFIG_PATH
mkdir -p "$work"
cc=${CC:-cc}
echo "PKG_CONFIG_PATH=$PKG_CONFIG_PATH"
echo "pkg-config --cflags --libs symdyn: $(pkg-config --cflags --libs symdyn)"
pkg-config --exact-version="$(pkg-config --modversion symdyn)" symdyn
# shellcheck disable=SC2046
"$cc" "$@" -o "$work/app_pc" "$src" $(pkg-config --cflags --libs symdyn) -lm
libdir=$(pkg-config --variable=libdir symdyn)
LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$work/app_pc"
