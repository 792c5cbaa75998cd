#!/bin/sh
# Builds quickstart.c with plain cc and pkg-config against an installed prefix:
#   examples/build-with-pkg-config.sh <prefix> <output executable>
set -eu
prefix=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
PKG_CONFIG_PATH="$prefix/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
export PKG_CONFIG_PATH
libdir=$(pkg-config --variable=libdir meshseq)
# shellcheck disable=SC2046 # pkg-config output is meant to be split
${CC:-cc} -std=c99 -Wall -Wextra -Werror -pedantic "$here/quickstart.c" \
  $(pkg-config --cflags --libs meshseq) -Wl,-rpath,"$libdir" -o "$out"
echo "built $out with: $(pkg-config --cflags --libs meshseq)"
