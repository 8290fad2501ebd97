#!/usr/bin/env bash
# Installs Khronos' glTF-Validator from the npm registry into
# tests/gltf/node_modules (git-ignored), so that the test
# "glTF outputs pass Khronos' glTF-Validator" runs instead of being skipped.
# Needs node and npm (Debian: apt-get install -y nodejs npm) and the network;
# CI does not run it (its only network is Debian's archive).
set -euo pipefail
cd "$(dirname "$0")"
npm install --no-save --no-audit --no-fund gltf-validator@2.0.0-dev.3.9
