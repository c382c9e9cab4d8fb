#!/usr/bin/env bash
# The first step of the wmr GitHub Action (action.yml): decides what to install, before the
# cache is looked up. Writes to "$GITHUB_OUTPUT":
#   renderer  cpu | gpu: WMR_RENDERER, or with `auto` gpu when any golden.toml below WMR_PATH
#             has `renderer = "gpu"`, else cpu
#   features  lean (`--no-default-features`: the CPU renderer only) for cpu, default for gpu
#   source    path (build the action's own checkout, GITHUB_ACTION_PATH) | git (WMR_VERSION)
#   revision  what is built: the action's source tree hash, or the commit WMR_VERSION names
#   repository  the git URL of a `git` source
#   cache-key   wmr-OS-REVISION-FEATURES, the key of the cached binary
# Inputs (environment): WMR_PATH, WMR_RENDERER, WMR_VERSION, WMR_REPOSITORY,
# WMR_ACTION_REPOSITORY (owner/name of the action), GITHUB_ACTION_PATH, GITHUB_SERVER_URL,
# RUNNER_OS. It only reads manifests (a bounded grep), never runs anything they name.
set -euo pipefail

path="${WMR_PATH:-goldens}"
renderer="${WMR_RENDERER:-auto}"
version="${WMR_VERSION:-}"
out="${GITHUB_OUTPUT:?GITHUB_OUTPUT is not set}"

case "$renderer" in
auto)
    if [ ! -d "$path" ]; then
        echo "::error::wmr: input path: $path is not a folder"
        exit 2
    fi
    renderer=cpu
    # Manifests may come from a pull request: read at most 4 MiB of each regular file (wmr's
    # manifest limit), follow links as wmr does, as deep as wmr searches.
    while IFS= read -r -d '' m; do
        if head -c 4194304 -- "$m" | grep -Eq '^[[:space:]]*renderer[[:space:]]*=[[:space:]]*"gpu"'; then
            renderer=gpu
            break
        fi
    done < <(find -L "$path" -maxdepth 17 -name golden.toml -type f -print0 2>/dev/null)
    ;;
cpu | gpu) ;;
*)
    echo "::error::wmr: input renderer: \`$renderer\` is not one of auto, cpu, gpu"
    exit 2
    ;;
esac
if [ "$renderer" = gpu ]; then features=default; else features=lean; fi

if [ -z "$version" ]; then
    source=path
    repository=""
    root="${GITHUB_ACTION_PATH:?GITHUB_ACTION_PATH is not set}"
    # The files the binary is built from; a tag that moves, or `uses: ./`, still gets the
    # binary of the source it names.
    built_from=()
    for f in Cargo.toml Cargo.lock build.rs src crates assets shaders scenarios; do
        if [ -e "$root/$f" ]; then built_from+=("$f"); fi
    done
    if [ ${#built_from[@]} -eq 0 ]; then
        echo "::error::wmr: $root holds no wmr source (Cargo.toml, src, ...)"
        exit 2
    fi
    revision="src-$(cd "$root" && find "${built_from[@]}" -path '*/target' -prune -o -type f -print0 |
        LC_ALL=C sort -z | xargs -0 -r sha256sum | sha256sum | cut -c1-16)"
else
    source=git
    repository="${WMR_REPOSITORY:-}"
    if [ -z "$repository" ]; then
        if [ -z "${WMR_ACTION_REPOSITORY:-}" ]; then
            echo "::error::wmr: input version needs input repository (the git URL of wmr)"
            exit 2
        fi
        repository="${GITHUB_SERVER_URL:-https://github.com}/${WMR_ACTION_REPOSITORY}"
    fi
    if [[ "$version" =~ ^[0-9a-f]{40}$ ]]; then
        revision="$version"
    else
        # A tag or branch: the commit it names now, so a moved branch is built again.
        revision="$(git ls-remote -- "$repository" "$version" "refs/tags/$version^{}" 2>/dev/null |
            awk 'END { if (NR) print $1 }')"
        if [ -z "$revision" ]; then
            echo "::error::wmr: input version: no tag or branch \`$version\` in $repository"
            exit 2
        fi
    fi
fi

{
    echo "renderer=$renderer"
    echo "features=$features"
    echo "source=$source"
    echo "revision=$revision"
    echo "repository=$repository"
    echo "cache-key=wmr-${RUNNER_OS:-Linux}-$revision-$features"
} >>"$out"
echo "wmr: $renderer sets ($features build), $source $revision"
