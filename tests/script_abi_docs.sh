#!/usr/bin/env bash
# sinew.h documents every load option and output the library accepts (tests/check_abi_docs.py).
set -euo pipefail
exec python3 "${SINEW_SOURCE_DIR:?}/tests/check_abi_docs.py" "$SINEW_SOURCE_DIR"
