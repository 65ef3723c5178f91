#!/usr/bin/env bash
# Build the FMUs: target/fmu/accpot.fmu (FMI 2.0 CS) and target/fmu/accpot_fmi3.fmu (FMI 3.0 CS).
#
# Each binary is the crate's cdylib built with exactly one FMI feature, so that it exports the
# function list of its standard and nothing else; modelDescription.xml is generated from the
# variable table in src/fmi/variables.rs by examples/write_model_description.rs.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
# Cargo's output folder (CARGO_TARGET_DIR if set); the FMUs always go to target/fmu.
build_dir=${CARGO_TARGET_DIR:-$root/target}
out=$root/target/fmu
stage=$out/stage
rm -rf "$stage"
mkdir -p "$stage/fmi2/binaries/linux64" "$stage/fmi3/binaries/x86_64-linux"

build() { # feature, destination
    cargo build --release --quiet --lib --no-default-features --features "$1"
    cp "$build_dir/release/libaccpot.so" "$2/accpot.so"
    strip --strip-debug "$2/accpot.so"
}
build fmi2 "$stage/fmi2/binaries/linux64"
cargo build --release --quiet --example write_model_description --no-default-features --features fmi2
"$build_dir/release/examples/write_model_description" fmi2 "$stage/fmi2"
"$build_dir/release/examples/write_model_description" fmi3 "$stage/fmi3"
build fmi3 "$stage/fmi3/binaries/x86_64-linux"

for v in fmi2 fmi3; do
    cp -r fmu/resources "$stage/$v/resources"
    cp -r fmu/documentation "$stage/$v/documentation"
done

python3 - "$stage" "$out" <<'PY'
import os, sys, zipfile
stage, out = sys.argv[1], sys.argv[2]
for version, name in (("fmi2", "accpot.fmu"), ("fmi3", "accpot_fmi3.fmu")):
    src = os.path.join(stage, version)
    with zipfile.ZipFile(os.path.join(out, name), "w", zipfile.ZIP_DEFLATED) as z:
        for folder, _, files in sorted(os.walk(src)):
            for f in sorted(files):
                path = os.path.join(folder, f)
                z.write(path, os.path.relpath(path, src).replace(os.sep, "/"))
PY
cp fmu/accpot_OspModelDescription.xml "$out/"
echo "wrote $out/accpot.fmu $out/accpot_fmi3.fmu $out/accpot_OspModelDescription.xml"
