# A GitHub Actions workflow: the sweep in 4 shards on a job matrix, merged by a last job.
# Copy to .github/workflows/ in a repository that has wmr installable (here: built from source).
name: wmr sweep
on: workflow_dispatch

jobs:
  shard:
    runs-on: ubuntu-latest
    strategy:
      matrix:
        shard: [0, 1, 2, 3]
    steps:
      - uses: actions/checkout@v4
      - run: cargo install --path . --locked
      - run: wmr sweep examples/sweep/lecture-wheels.toml --shard ${{ matrix.shard }}/4 --out shard-${{ matrix.shard }} --renderer cpu
      - uses: actions/upload-artifact@v4
        with:
          name: shard-${{ matrix.shard }}
          path: shard-${{ matrix.shard }}

  merge:
    needs: shard
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - run: cargo install --path . --locked
      - uses: actions/download-artifact@v4
        with:
          pattern: shard-*
      - run: wmr sweep merge shard-* --out sweep --renderer cpu
      - uses: actions/upload-artifact@v4
        with:
          name: sweep
          path: sweep
