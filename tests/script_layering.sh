#!/usr/bin/env bash
# No folder includes a higher layer's headers, and front ends reach Sinew only through
# include/sinew/sinew.h (the rules are in tests/check_layering.py).
set -euo pipefail
exec python3 "${SINEW_SOURCE_DIR:?}/tests/check_layering.py" "$SINEW_SOURCE_DIR"
