# The wmr GitHub Action: checks the golden sets of a repository with `wmr check`, writes the job
# summary, and on failure uploads the HTML report, the difference images, the pull-request
# comment and the proposed new golden files as one artifact. `uses: OWNER/wmr@REV` pins wmr
# itself: by default the action builds the wmr of its own checkout (no git URL, no token).
# The shell logic is in action/*.sh (tested by tests/it/action.rs).
name: wmr golden check
description: Check wmr golden sets (draw each scenario again and compare), with a job summary, a PR comment body and proposed new goldens.
author: wmr
branding:
  icon: check-square
  color: blue

inputs:
  path:
    description: The folder of golden sets (searched for golden.toml manifests, itself and below).
    required: false
    default: goldens
  version:
    description: A wmr release tag, branch or commit to install instead of the action's own revision (then built from `repository`).
    required: false
    default: ""
  repository:
    description: The git URL of wmr, used only when `version` is set; default the action's own repository on this server.
    required: false
    default: ""
  renderer:
    description: "auto (gpu when any manifest under `path` has renderer = \"gpu\", else cpu), cpu or gpu: cpu installs the lean build and no Vulkan driver."
    required: false
    default: auto
  args:
    description: "More `wmr check` flags, quoted as in a shell but never expanded, e.g. --scenarios 'scenarios/*.toml' --strict-version."
    required: false
    default: ""
  artifact-name:
    description: The name of the artifact uploaded on failure.
    required: false
    default: wmr-golden-report
  install:
    description: "false: use the wmr already on PATH (installed by an earlier step) and install nothing."
    required: false
    default: "true"

outputs:
  exit-code:
    description: wmr check's exit code (0 all match, 1 a difference, 2 bad input, 3 the check could not be made).
    value: ${{ steps.check.outputs.exit-code }}
  pr-comment:
    description: The file holding the Markdown body of a pull-request comment (empty when none was written).
    value: ${{ steps.check.outputs.pr-comment }}
  report-dir:
    description: The folder of the report, difference images, PR comment and proposal (the artifact's contents).
    value: ${{ steps.check.outputs.report-dir }}

runs:
  using: composite
  steps:
    - id: plan
      shell: bash
      run: bash "$GITHUB_ACTION_PATH/action/plan.sh"
      env:
        WMR_PATH: ${{ inputs.path }}
        WMR_RENDERER: ${{ inputs.renderer }}
        WMR_VERSION: ${{ inputs.version }}
        WMR_REPOSITORY: ${{ inputs.repository }}
        WMR_ACTION_REPOSITORY: ${{ github.action_repository }}

    # Restored and saved apart: actions/cache saves only when the job succeeds, and a first
    # check of a pull request often fails. Another revision's entry (restore-keys) brings
    # cargo's registry back, and is not a hit: the install builds (--force) and saves anew.
    - id: cache
      if: inputs.install != 'false'
      uses: actions/cache/restore@v4
      with:
        path: |
          ~/.cargo/bin/wmr
          ~/.cargo/registry/index/
          ~/.cargo/registry/cache/
          ~/.cargo/git/db/
        key: ${{ steps.plan.outputs.cache-key }}
        restore-keys: wmr-${{ runner.os }}-

    - id: install
      shell: bash
      run: bash "$GITHUB_ACTION_PATH/action/install.sh"
      env:
        WMR_INSTALL: ${{ inputs.install }}
        WMR_CACHE_HIT: ${{ steps.cache.outputs.cache-hit }}
        WMR_RENDERER: ${{ steps.plan.outputs.renderer }}
        WMR_FEATURES: ${{ steps.plan.outputs.features }}
        WMR_SOURCE: ${{ steps.plan.outputs.source }}
        WMR_REVISION: ${{ steps.plan.outputs.revision }}
        WMR_GIT_URL: ${{ steps.plan.outputs.repository }}

    - if: inputs.install != 'false' && steps.cache.outputs.cache-hit != 'true'
      uses: actions/cache/save@v4
      with:
        path: |
          ~/.cargo/bin/wmr
          ~/.cargo/registry/index/
          ~/.cargo/registry/cache/
          ~/.cargo/git/db/
        key: ${{ steps.plan.outputs.cache-key }}

    - id: check
      shell: bash
      run: bash "$GITHUB_ACTION_PATH/action/check.sh"
      env:
        WMR_PATH: ${{ inputs.path }}
        WMR_ARGS: ${{ inputs.args }}

    - if: failure() && steps.check.outputs.report-dir != ''
      uses: actions/upload-artifact@v4
      with:
        name: ${{ inputs.artifact-name }}
        path: ${{ steps.check.outputs.report-dir }}
        if-no-files-found: warn
