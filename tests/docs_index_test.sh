#!/usr/bin/env bash
# The README's documentation table lists every page in docs/ (and docs/dev/).
#   docs_index_test.sh SOURCE_DIR
set -euo pipefail
src=$1
missing=0
while IFS= read -r page; do
  rel=${page#"$src/"}
  grep -qF "]($rel)" "$src/README.md" || { echo "README.md does not list $rel"; missing=1; }
done < <(find "$src/docs" -name '*.md' | sort)
[ $missing -eq 0 ] && echo "README lists every page of docs/"
exit $missing
