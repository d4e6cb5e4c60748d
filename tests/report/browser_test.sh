#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Browser test of report.html: report_fixture plans a 3-part tower and writes the page, headless
# Chromium opens it from file:// with ?selftest=1, and the page's self-test (tamp/report/report.js)
# reports into <pre id="selftest" data-result="pass|fail"> whether the scene drew (WebGL canvas read
# back: enough non-background pixels), moving the slider moved the robots (world positions of the
# drawn links before and after an input event), the picture and the chart cursor followed, and all
# three parts end placed. --dump-dom prints the DOM once the virtual time budget has run out.
# schedule.svg is also opened on its own, which fails on XML that is not well-formed.
#
# Flags: --headless=new with --use-angle=swiftshader --enable-unsafe-swiftshader gives WebGL on the
# CPU (no GPU, no display); --no-sandbox because CI runs as root; a throw-away --user-data-dir so
# parallel runs do not share a profile.
#
# usage: browser_test.sh REPORT_FIXTURE OUT_DIR. Exit 0 pass, 1 fail, 77 skipped (no chromium, or
# the library was built without three.js).
set -uo pipefail
fixture="$1"
out="$2"

chromium="${STAMP_CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}"
if [ -z "$chromium" ]; then
  echo "SKIP: chromium is not installed (scripts/setup.sh installs it)"
  exit 77
fi

rm -rf "$out"
mkdir -p "$out"
"$fixture" "$out"
rc=$?
if [ $rc -eq 77 ]; then
  echo "SKIP: the library was built without three.js"
  exit 77
elif [ $rc -ne 0 ]; then
  echo "FAIL: report_fixture exited with $rc"
  exit 1
fi

profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
timeout 300 "$chromium" --headless=new --no-sandbox --disable-gpu --use-angle=swiftshader \
  --enable-unsafe-swiftshader --no-first-run --no-default-browser-check --disable-extensions \
  --user-data-dir="$profile" --window-size=1200,900 --virtual-time-budget=30000 \
  --dump-dom "file://$out/report.html?selftest=1&expectParts=3" >"$out/dom.html" 2>"$out/chromium.log"
rc=$?
if [ $rc -ne 0 ]; then
  echo "FAIL: chromium exited with $rc; its log:"
  tail -n 30 "$out/chromium.log"
  exit 1
fi

# schedule.svg opened as an XML document: Chromium's XML parser inserts a <parsererror> element
# into what it shows when the file is not well-formed.
if ! timeout 120 "$chromium" --headless=new --no-sandbox --disable-gpu --no-first-run --user-data-dir="$profile" \
    --dump-dom "file://$out/schedule.svg" >"$out/schedule-dom.txt" 2>>"$out/chromium.log"; then
  echo "FAIL: chromium could not open schedule.svg"
  exit 1
fi
if grep -q "parsererror" "$out/schedule-dom.txt" || ! grep -q "<rect class=\"task" "$out/schedule-dom.txt"; then
  echo "FAIL: schedule.svg is not well-formed XML with task bars:"
  head -c 2000 "$out/schedule-dom.txt"
  exit 1
fi

# The self-test's JSON (the <pre> element's text).
sed -n '/<pre id="selftest"/,/<\/pre>/{p;/<\/pre>/q}' "$out/dom.html" | tee "$out/selftest.txt"
if ! grep -q '<pre id="selftest"[^>]*data-result="pass"' "$out/dom.html"; then
  echo "FAIL: the page's self-test did not pass (DOM: $out/dom.html, log: $out/chromium.log)"
  grep -i "console\|error" "$out/chromium.log" | tail -n 20
  exit 1
fi
echo "PASS: report.html draws and follows the slider in headless Chromium"
exit 0
