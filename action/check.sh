#!/usr/bin/env bash
# The check step of the wmr GitHub Action (action.yml): runs `wmr check` on WMR_PATH with
# every report a pull request needs, all in one folder (WMR_OUT, default
# "$RUNNER_TEMP/wmr-golden-report") that the action uploads as an artifact on failure:
#   report.html     the page of the check (pictures embedded)
#   diffs/          difference images of the failing images
#   pr-comment.md   the compact body of a sticky pull-request comment
#   proposal/       the new golden files (`--update --propose`; the golden folder is untouched),
#                   to apply with `wmr check DIR --apply proposal/`
# The job summary ("$GITHUB_STEP_SUMMARY") gets the summary-mode report, which links the run
# page (where the artifact is) instead of runner-local images. Writes `exit-code`,
# `pr-comment` (the file, when written) and `report-dir` to "$GITHUB_OUTPUT" and exits with
# wmr's exit code (0 all match, 1 a difference, 2 bad input, 3 the check could not be made).
# WMR_ARGS: more `wmr check` flags (quoted as in a shell, never expanded).
set -euo pipefail

path="${WMR_PATH:-goldens}"
out="${WMR_OUT:-${RUNNER_TEMP:?RUNNER_TEMP is not set}/wmr-golden-report}"
gh_out="${GITHUB_OUTPUT:?GITHUB_OUTPUT is not set}"
summary="${GITHUB_STEP_SUMMARY:-$out/summary.md}"
run_url="${GITHUB_SERVER_URL:-https://github.com}/${GITHUB_REPOSITORY:?GITHUB_REPOSITORY is not set}/actions/runs/${GITHUB_RUN_ID:?GITHUB_RUN_ID is not set}"
# WMR_ARGS split as xargs does: at white space, with '...', "..." and \ quoting, and no
# expansion of any kind (no globs, no variables, no commands).
words="$(mktemp)"
if ! printf '%s' "${WMR_ARGS:-}" | xargs -r printf '%s\0' >"$words"; then
    echo "::error::wmr: input args: unmatched quote in: ${WMR_ARGS:-}"
    exit 2
fi
mapfile -d '' -t extra <"$words"
rm -f -- "$words"

# Lavapipe complains on stderr without it.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
    XDG_RUNTIME_DIR="$(mktemp -d)"
    export XDG_RUNTIME_DIR
fi

rm -rf -- "$out"
mkdir -p -- "$out"
code=0
wmr check "$path" \
    --diff-dir "$out/diffs" \
    --html "$out/report.html" \
    --report "$summary" --report-mode summary --artifact-url "$run_url" \
    --pr-comment "$out/pr-comment.md" \
    --update --propose "$out/proposal" \
    "${extra[@]}" || code=$?

{
    echo "exit-code=$code"
    echo "report-dir=$out"
    if [ -f "$out/pr-comment.md" ]; then echo "pr-comment=$out/pr-comment.md"; else echo "pr-comment="; fi
} >>"$gh_out"
case "$code" in
0) ;;
1) echo "::error::wmr check: images differ from the golden sets in $path (exit 1); the report and the proposed new goldens are in the artifact" ;;
2) echo "::error::wmr check: bad input (exit 2): an invalid manifest, scenario or flag" ;;
3) echo "::error::wmr check: the check could not be made (exit 3): a missing renderer or a broken golden file, not a changed picture" ;;
*) echo "::error::wmr check ended with exit code $code" ;;
esac
exit "$code"
