#!/usr/bin/env bash
# Install, build, and run every test; the bad-input tests run again under
# AddressSanitizer and UBSan (volumes, meshes, lines), and so do the viewer
# server's protocol tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVOL2_SANITIZE=ON >/dev/null
cmake --build build-asan -j"$(nproc)" --target vol2-cli io_bad_input_test cli_test serve_protocol_test \
  mesh_io_test line_reader_test
ASAN_OPTIONS=detect_leaks=0 ctest --test-dir build-asan --output-on-failure -j"$(nproc)" \
  -R 'bad_input|Cli|Serve|Outbox|Protocol|MeshIo|LineReader'
