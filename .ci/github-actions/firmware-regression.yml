# Firmware regression on GitHub Actions (docs/ci.md). Copy to .github/workflows/firmware-regression.yml.
# Every push and pull request: build, run the regression suite and the goldens, publish the JUnit, keep
# the run folders when something failed. Pull requests also compare their firmware with main's (A/B).
name: firmware-regression
on:
  push:
  pull_request:
jobs:
  regression:
    runs-on: ubuntu-latest
    container: debian:12          # the harness's platform: Debian packages only (scripts/bootstrap.sh)
    timeout-minutes: 60
    steps:
      - name: Tools the checkout needs
        run: apt-get update -qq && apt-get install -y -qq --no-install-recommends git ca-certificates
      - uses: actions/checkout@v4
        with:
          fetch-depth: 0          # main is needed for the A/B baseline
      - name: Install and build
        run: scripts/bootstrap.sh
      - name: Regression suite
        run: build/bin/hil test scenarios/regression -j 2 --out runs/regression
      - name: Goldens
        run: |
          for golden in tests/golden/*.json; do
            scenario=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["scenario_file"])' "$golden")
            build/bin/hil run "$scenario" --golden tests/golden --out "runs/golden/$(basename "$golden" .json)"
          done
      - name: Firmware A/B against main
        if: github.event_name == 'pull_request'
        run: |
          git config --global --add safe.directory "$PWD"
          git worktree add ../baseline origin/main
          ../baseline/scripts/bootstrap.sh
          build/bin/hil test scenarios/regression -j 2 --out runs/ab --baseline-firmware ../baseline/build/bin/hil-firmware
          cat runs/ab/summary.md >> "$GITHUB_STEP_SUMMARY"
      - name: Whole test suite
        run: ctest --test-dir build --output-on-failure -j 2
      - name: Publish the suite's summary
        if: always()
        run: if [ -f runs/regression/summary.md ]; then cat runs/regression/summary.md >> "$GITHUB_STEP_SUMMARY"; fi
      - name: JUnit
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: runs/regression/junit.xml
      - name: Keep the run folders of a failed job
        if: failure()
        uses: actions/upload-artifact@v4
        with:
          name: regression-runs
          path: |
            runs/
            build/tests/harness/regression/regression-suite/
          retention-days: 14
