#!/usr/bin/env bash
# Install VOL2 into a scratch prefix, build the example against it with
# find_package(vol2), run it, and check that it wrote a PNG.
set -euo pipefail
build=$1 source=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$source/examples" -B "$tmp/example" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/example" >/dev/null
"$tmp/example/render_in_memory" "$tmp/out.png"
head -c 8 "$tmp/out.png" | od -An -c | grep -q 'P   N   G' || { echo "no PNG written"; exit 1; }
"$tmp/prefix/bin/vol2" info shepp-logan:16 --json | grep -q '"dims":\[16,16,16\]' || { echo "installed vol2 does not run"; exit 1; }
# the installed viewer finds its page in PREFIX/share/vol2/web
"$tmp/prefix/bin/vol2" serve shepp-logan:16 --port 0 >"$tmp/serve.out" 2>&1 &
serve_pid=$!
for _ in $(seq 100); do grep -q 'http://' "$tmp/serve.out" && break; sleep 0.1; done
port=$(grep -o 'http://[0-9.]*:[0-9]*' "$tmp/serve.out" | sed 's/.*://')
page=""
if [ -n "$port" ]; then
  exec 3<>"/dev/tcp/127.0.0.1/$port"
  printf 'GET / HTTP/1.0\r\n\r\n' >&3
  page=$(cat <&3)
  exec 3<&-
fi
kill "$serve_pid"; wait "$serve_pid" || true
grep -q 'VOL2 viewer' <<<"$page" || { echo "installed vol2 serve does not serve its page: $(cat "$tmp/serve.out")"; exit 1; }
echo "installed package builds and renders"
