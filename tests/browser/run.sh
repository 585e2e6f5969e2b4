#!/usr/bin/env bash
# Every shipped report as a reader sees it: headless Chromium at 1280 px.
# Installs Debian's chromium when absent (needs root), renders every report of experiments/
# with `inerterlab run` (the release binary, as `cargo run --release -- run` makes it, or
# INERTERLAB_BIN: CI passes the one `cargo test` built; the
# project's cache/ is used, so a warm run takes seconds; the reports go to a temp dir, the
# working tree's reports/ are left alone), then loads each HTML report with check.js injected
# and fails a report when:
#   - the page is wider than the window (sideways scrolling),
#   - a table or figure reaches past the window or scrolls sideways inside its container,
#   - a figure (svg, img) has no size or an image did not load.
# Folded <details> are opened first, so a long table's whole rows are checked too.
# BROWSER_REPORTS=DIR checks the HTML files of DIR instead of rendering them (for iterating
# on templates).
set -euo pipefail
cd "$(dirname "$0")/../.."
REPO=$PWD
started=$(date +%s)
say() { echo "browser test [$(( $(date +%s) - started )) s]: $*"; }
WIDTH=1280
HEIGHT=900

CHROMIUM=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$CHROMIUM" ]; then
    [ "$(id -u)" = 0 ] || { echo "browser test: chromium is not installed and this is not root" >&2; exit 1; }
    say "installing chromium"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core >/dev/null
    CHROMIUM=$(command -v chromium)
fi

W=$(mktemp -d /tmp/inerterlab-browser.XXXXXX)
trap 'rm -rf "$W"' EXIT

if [ -n "${BROWSER_REPORTS:-}" ]; then
    REPORTS=$BROWSER_REPORTS
else
    # The reports `cargo run --release -- run` ships (a no-op build when the binary is fresh).
    if [ -z "${INERTERLAB_BIN:-}" ]; then
        cargo build --release --quiet --bin inerterlab
    fi
    BIN=${INERTERLAB_BIN:-${CARGO_TARGET_DIR:-$REPO/target}/release/inerterlab}
    REPORTS=$W/reports
    "$BIN" run --yes --reports-dir "$REPORTS" > "$W/run.log" 2>&1 || { cat "$W/run.log" >&2; exit 1; }
    say "rendered $(ls "$REPORTS"/*.html | wc -l) reports"
fi

passed=0
failed=0
for html in "$REPORTS"/*.html; do
    name=$(basename "$html" .html)
    # The page with the check appended, beside the original so relative links still resolve.
    page="$(dirname "$html")/.browser-check-$name.html"
    { cat "$html"; printf '<script>\n'; cat "$REPO/tests/browser/check.js"; printf '</script>\n'; } > "$page"
    verdict=$("$CHROMIUM" --headless --disable-gpu --no-sandbox --hide-scrollbars \
        --window-size=$WIDTH,$HEIGHT --virtual-time-budget=10000 --dump-dom "file://$(realpath "$page")" \
        2>"$W/chromium.log" \
        | sed -n '/BROWSER-CHECK-BEGIN/,/BROWSER-CHECK-END/p' | sed -e '1s/.*BROWSER-CHECK-BEGIN//' -e '/BROWSER-CHECK-END/d' \
        | sed -e '/^$/d' -e 's/&lt;/</g' -e 's/&gt;/>/g' -e 's/&amp;/\&/g')
    rm -f "$page"
    summary=$(printf '%s\n' "$verdict" | head -n 1)
    if [ "$(printf '%s\n' "$verdict" | sed -n 2p)" = ok ] && [ "$(printf '%s\n' "$verdict" | wc -l)" = 2 ]; then
        passed=$((passed + 1))
        echo "PASS $name ($summary)"
    else
        failed=$((failed + 1))
        if [ -z "$verdict" ]; then
            echo "FAIL $name: the check never ran (chromium: $(tail -n 3 "$W/chromium.log" | tr '\n' ' '))"
        else
            echo "FAIL $name ($summary)"
            printf '%s\n' "$verdict" | tail -n +2 | head -n 20 | sed 's/^/    /'
        fi
    fi
done
say "done"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ] && [ "$passed" -gt 0 ]
