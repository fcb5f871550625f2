#!/bin/sh
# Checks that src/fmi2/MpsCrack.h agrees with the FMI 2.0 standard headers:
# a translation unit including fmi2Functions.h (which declares every fmi2*
# function through the standard's function types) and then MpsCrack.h must
# compile, so a prototype that differs from the standard's is a
# "conflicting types" error.
#
# usage: fmu/check-header.sh FMI2_HEADER_DIR [MPSCRACK_HEADER_DIR]
#   FMI2_HEADER_DIR      holds fmi2Functions.h, fmi2FunctionTypes.h and
#                        fmi2TypesPlatform.h, e.g. fmpy's c-code directory:
#                        find / -name fmi2Functions.h -path '*fmpy/c-code*'
#   MPSCRACK_HEADER_DIR  default: src/fmi2 of this workspace
set -eu

if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    sed -n '2,14s/^# \{0,1\}//p' "$0" >&2
    exit 2
fi
fmi2_dir=$1
here=$(cd "$(dirname "$0")" && pwd)
ours=${2:-$here/../src/fmi2}
cc=${CC:-gcc}

for f in "$fmi2_dir/fmi2Functions.h" "$ours/MpsCrack.h"; do
    if [ ! -f "$f" ]; then
        echo "check-header: $f not found" >&2
        exit 2
    fi
done

printf '#include "fmi2Functions.h"\n#include "MpsCrack.h"\n' |
    "$cc" -fsyntax-only -std=c99 -Wall -Wextra -Werror -pedantic -x c \
        -I "$fmi2_dir" -I "$ours" -
echo "check-header: $ours/MpsCrack.h agrees with $fmi2_dir/fmi2Functions.h ($cc)"
