#!/bin/sh
# latex_compile.sh CLI PDFLATEX WORKDIR: `symdyn latex --standalone` of each
# lecture example and of examples/arm3.sdm, compiled with pdflatex.
# Exit 77 (ctest: skipped) when pdflatex is not installed.
cli=$1 pdflatex=$2 work=$3
if [ -z "$pdflatex" ] || [ ! -x "$pdflatex" ]; then
    echo "skipped: pdflatex is not installed"
    exit 77
fi
rm -rf "$work" && mkdir -p "$work" || exit 1
status=0
# the lecture examples from their one list (examples/lecture/examples.txt)
for model in $(sed -n 's|^\([A-Za-z0-9_][A-Za-z0-9_]*\)$|examples/lecture/\1.sdm|p' examples/lecture/examples.txt) examples/arm3.sdm; do
    name=$(basename "$model" .sdm)
    "$cli" latex --standalone "$model" > "$work/$name.tex" || { echo "FAIL: symdyn latex $model"; status=1; continue; }
    if (cd "$work" && "$pdflatex" -interaction=nonstopmode -halt-on-error "$name.tex" > "$name.out" 2>&1) \
       && [ -s "$work/$name.pdf" ]; then
        echo "ok: $name.pdf"
    else
        echo "FAIL: pdflatex $name.tex"; tail -20 "$work/$name.out"; status=1
    fi
done
exit $status
