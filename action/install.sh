#!/usr/bin/env bash
# The install step of the wmr GitHub Action (action.yml), after the cache lookup: Mesa's
# software Vulkan driver (lavapipe) for GPU sets only, then wmr itself with
# `cargo install --locked` when the cache had no binary for this revision and feature set: the
# lean build (`--no-default-features`, the CPU renderer only: no wgpu, no openh264) for CPU
# sets, the default features for GPU sets. Inputs (environment): what plan.sh wrote
# (WMR_RENDERER, WMR_FEATURES, WMR_SOURCE, WMR_REVISION, WMR_GIT_URL), WMR_CACHE_HIT
# (`true` on a hit), WMR_INSTALL (`false`: use the wmr on PATH, install nothing),
# GITHUB_ACTION_PATH.
set -euo pipefail

if [ "${WMR_INSTALL:-true}" = false ]; then
    if ! command -v wmr >/dev/null; then
        echo "::error::wmr: input install is false, but there is no wmr on PATH"
        exit 2
    fi
    echo "wmr: using $(command -v wmr) (install: false)"
    exit 0
fi

if [ "${WMR_RENDERER:?}" = gpu ] && ! dpkg -s mesa-vulkan-drivers >/dev/null 2>&1; then
    echo "wmr: GPU sets: installing mesa-vulkan-drivers"
    sudo DEBIAN_FRONTEND=noninteractive apt-get update -q
    sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends mesa-vulkan-drivers
fi

if [ "${WMR_CACHE_HIT:-}" = true ] && command -v wmr >/dev/null; then
    echo "wmr: cached $(command -v wmr)"
    exit 0
fi

flags=(--locked --force)
if [ "${WMR_FEATURES:?}" = lean ]; then flags+=(--no-default-features); fi
case "${WMR_SOURCE:?}" in
path) flags+=(--path "${GITHUB_ACTION_PATH:?}") ;;
git) flags+=(--git "${WMR_GIT_URL:?}" --rev "${WMR_REVISION:?}" wmr) ;;
*)
    echo "::error::wmr: unknown source $WMR_SOURCE"
    exit 2
    ;;
esac
echo "wmr: cargo install ${flags[*]}"
cargo install "${flags[@]}"
