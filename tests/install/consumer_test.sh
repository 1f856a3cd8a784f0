#!/usr/bin/env bash
# Installs the built tree into a scratch prefix and builds and runs tests/install/consumer
# against it with find_package(uwbkit): proves the install tree and package config work.
set -euo pipefail
build=$1
prefix=$2
src=$(cd "$(dirname "$0")" && pwd)/consumer
rm -rf "$prefix" "$prefix-consumer"
cmake --install "$build" --prefix "$prefix" > /dev/null
cmake -S "$src" -B "$prefix-consumer" -DCMAKE_PREFIX_PATH="$prefix" > /dev/null
cmake --build "$prefix-consumer" > /dev/null
"$prefix-consumer/consumer"
echo "consumer built and ran against the install tree"
