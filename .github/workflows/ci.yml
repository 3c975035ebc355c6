# Hosted CI: runs the project's own CI script and keeps what it rendered for inspection.
name: ci
on:
  push:
  pull_request:
jobs:
  ci:
    runs-on: ubuntu-24.04
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@master
        with:
          toolchain: "1.95.0"
          components: rustfmt, clippy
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
      - name: Vulkan software driver (lavapipe) for the headless viewer's screenshots
        run: sudo apt-get update -qq && sudo apt-get install -y -qq mesa-vulkan-drivers libvulkan1
      - name: .ci/run (fmt, clippy, tests, render every scene, screenshots, rerun rrd verify/compare)
        run: bash .ci/run
        env:
          # .ci/run builds into ~/.cache/cannula-target (cached above) when CARGO_TARGET_DIR is unset.
          CI_ARTIFACTS: ${{ github.workspace }}/ci-artifacts
      - name: Upload the recordings, the solve JSON and the summary
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: cannula-recordings
          path: ci-artifacts/
          if-no-files-found: warn
