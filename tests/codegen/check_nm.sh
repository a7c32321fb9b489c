#!/bin/sh
# check_nm.sh NM OBJECT -- a compiled generated header must define the code
# (the exercise function) and reference no allocator, stdio or exit symbol.
nm="$1"
obj="$2"
syms=$("$nm" "$obj") || { echo "nm failed on $obj"; exit 1; }
echo "$syms" | grep -q 'codegen_strict_exercise' || { echo "no code in $obj"; exit 1; }
bad=$(echo "$syms" | grep -E ' [Uu] ' | grep -E 'malloc|calloc|realloc|free|printf|puts|putchar|fopen|fwrite|exit|abort|memset|memcpy' )
if [ -n "$bad" ]; then
    echo "forbidden references in $obj:"
    echo "$bad"
    exit 1
fi
echo "ok: $(echo "$syms" | grep -c ' U ') undefined symbols, none forbidden"
exit 0
