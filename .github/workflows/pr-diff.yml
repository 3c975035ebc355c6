# Pull requests: render every scene of the base and of the PR, run `cannula diff` on the two sets
# (recordings and solve reports, matched by name), put its markdown in the job summary, and keep
# both sets of recordings, reports and screenshots as artifacts.
name: pr-diff
on:
  pull_request:
jobs:
  diff:
    runs-on: ubuntu-24.04
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
        with:
          fetch-depth: 0
      - uses: dtolnay/rust-toolchain@master
        with:
          toolchain: "1.95.0"
      - name: Cache the build, the cargo registry and the Python venv with rerun-sdk
        uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            ~/.cargo/git
            ~/.cache/cannula-target
            ~/.cache/cannula-venv
          key: cannula-${{ runner.os }}-${{ hashFiles('Cargo.lock') }}
          restore-keys: cannula-${{ runner.os }}-
      - name: Vulkan software driver for the headless viewer's screenshots, and python3-venv
        run: sudo apt-get update -qq && sudo apt-get install -y -qq mesa-vulkan-drivers libvulkan1 python3-venv
      - name: rerun-sdk 0.36.3 in a virtual environment
        run: |
          venv="$HOME/.cache/cannula-venv"
          "$venv/bin/python" -c 'import rerun; assert rerun.__version__ == "0.36.3"' 2>/dev/null || {
            rm -rf "$venv"; python3 -m venv "$venv"
            "$venv/bin/python" -m pip install --quiet rerun-sdk==0.36.3; }
      - name: Render the PR's scenes
        run: bash .ci/render "$GITHUB_WORKSPACE/artifacts/new" "$HOME/.cache/cannula-venv/bin/python"
      - name: Render the base's scenes (with this PR's render script, in a worktree of the base)
        run: |
          git worktree add "$RUNNER_TEMP/base" "${{ github.event.pull_request.base.sha }}"
          CANNULA_REPO="$RUNNER_TEMP/base" bash .ci/render "$GITHUB_WORKSPACE/artifacts/old" "$HOME/.cache/cannula-venv/bin/python"
      - name: cannula diff base → PR (job summary)
        run: |
          set +e
          cargo run --release -q -- diff artifacts/old artifacts/new --format markdown --markdown artifacts/diff.md
          rc=$?
          cat artifacts/diff.md >> "$GITHUB_STEP_SUMMARY"
          # 0 same, 1 differs (shown, not a failure), 2 cannot compare (a failure).
          [ "$rc" -le 1 ]
      - name: Upload both sets (recordings, reports, screenshots) and the diff
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: cannula-pr-diff
          path: artifacts/
          if-no-files-found: warn
