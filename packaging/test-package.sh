#!/usr/bin/env bash
# Builds AIR's .deb and installs it into a fresh root, then runs the installed program from
# there (README: Packaging). Usage:
#   packaging/test-package.sh BUILD_DIR            dpkg -x into an empty folder + checks
#   packaging/test-package.sh BUILD_DIR --chroot   also a Debian 12 chroot made by debootstrap
#                                                  (root, network; the base root is cached in
#                                                  BUILD_DIR/package/bookworm-base)
# What it checks:
#   - the package's control data: its Depends (computed by dpkg-shlibdeps) name the runtime
#     libraries the binary links, and apt can resolve them (apt-get install --simulate);
#   - its files: bin/air, share/air (scenes, shaders, content), the udev rules, the desktop entry;
#   - the installed program: `air --help`, `air sim render --scene room --frames 1` from the
#     installed resources (a scene that exists only in the installed share/air renders, so the
#     binary found bin/../share/air), and `air run --sim --headless --frames 5` when `air --help`
#     lists a run subcommand.
# In the chroot, apt installs the package with its dependencies from the Debian mirror and the
# same commands run there, so nothing from this machine's build or libraries is involved.
set -euo pipefail

build="$(cd "${1:?usage: test-package.sh BUILD_DIR [--chroot]}" && pwd)"
mode="${2:-}"
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="$build/package/test"
rm -rf "$work"
mkdir -p "$work"
step() { echo "test-package: $*"; }
fail() { echo "test-package: FAIL: $*" >&2; exit 1; }

step "building the package (cpack)"
(cd "$build" && cpack -G DEB >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack"; }
deb="$(ls -t "$build"/package/air_*.deb | head -1)"
[ -f "$deb" ] || fail "no .deb in $build/package"
step "package: $deb ($(du -h "$deb" | cut -f1))"

# Control data: dependencies found by dpkg-shlibdeps for what the binary links.
dpkg-deb -I "$deb" >"$work/control.txt"
depends="$(dpkg-deb -f "$deb" Depends)"
step "Depends: $depends"
for lib in libopenni2-0 libfreenect0.5 libusb-1.0-0 libserialport0 libglfw3 libepoxy0 \
           libembree3-3 libvtk9.1 libyaml-cpp0.7 libc6 libstdc++6; do
  echo "$depends" | grep -q "\b$lib\b" || fail "Depends lacks $lib"
done
echo "$depends" | grep -q "libopencv-core406" || fail "Depends lacks OpenCV (libopencv-core406)"
[ "$(dpkg-deb -f "$deb" Recommends)" = "opencv-data, libgl1-mesa-dri" ] || fail "Recommends"

# Files.
dpkg-deb -c "$deb" | awk '{print $6}' >"$work/files.txt"
for f in ./usr/bin/air ./usr/share/air/scenes/room.yaml ./usr/share/air/shaders/projection_pass1.vert \
         ./usr/share/air/content/pipes_demo.yaml ./usr/lib/udev/rules.d/60-air.rules \
         ./usr/share/air/udev/60-air.rules ./usr/share/applications/air.desktop \
         ./usr/share/icons/hicolor/scalable/apps/air.svg ./usr/share/doc/air/README.md; do
  grep -qx "$f" "$work/files.txt" || fail "the package lacks $f"
done
if grep -q "make_" "$work/files.txt"; then fail "asset generators were packaged"; fi
if command -v desktop-file-validate >/dev/null; then
  dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/share/applications/air.desktop >"$work/air.desktop"
  desktop-file-validate "$work/air.desktop" || fail "desktop entry"
fi

# The commands, run as an installed program: HOME, cwd and resources all elsewhere.
run_installed() {  # run_installed HOST_OUT INNER_OUT AIR_COMMAND...: results to HOST_OUT,
  local out="$1" inner="$2"  # which the command itself sees as INNER_OUT
  shift 2
  "$@" --help >"$out/help.txt" || fail "air --help"
  grep -q "sim" "$out/help.txt" || fail "air --help does not list sim"
  "$@" sim render --scene room --out "$inner/render" --frames 1 >"$out/render.log" 2>&1 ||
    { cat "$out/render.log"; fail "air sim render"; }
  for f in front_depth_0000.png front_color_0000.png rear_depth_0000.png observer_0000.png rig.yaml; do
    [ -s "$out/render/$f" ] || fail "sim render wrote no $f"
  done
  if grep -qE "^  run " "$out/help.txt"; then
    "$@" run --sim --headless --frames 5 >"$out/run.log" 2>&1 || { cat "$out/run.log"; fail "air run"; }
    step "air run --sim --headless --frames 5: ok"
  else
    step "air --help lists no run subcommand: air run --sim --headless not tried"
  fi
}

step "fresh root: dpkg -x"
root="$work/root"
mkdir -p "$root"
dpkg -x "$deb" "$root"
# A scene only the installed share/air has: found only if the binary finds share/air from its
# own location (bin/../share/air), not from the build's source tree.
cp "$root/usr/share/air/scenes/room.yaml" "$root/usr/share/air/scenes/installed_only.yaml"
out="$work/run"
mkdir -p "$out"
(cd "$out" && env -u AIR_RESOURCE_DIR HOME="$out" "$root/usr/bin/air" sim render \
  --scene installed_only --out "$out/installed_only" --frames 1 >"$out/installed_only.log" 2>&1) ||
  { cat "$out/installed_only.log"; fail "the installed air does not find its share/air"; }
(cd "$out" && run_installed "$out" "$out" env -u AIR_RESOURCE_DIR HOME="$out" "$root/usr/bin/air")
step "dpkg -x root: air --help and air sim render ran from the installed files"

if command -v apt-get >/dev/null && [ -n "$(ls /var/lib/apt/lists/ 2>/dev/null | grep -v lock)" ]; then
  apt-get install --simulate --no-install-recommends "$deb" >"$work/apt-simulate.txt" 2>&1 ||
    { cat "$work/apt-simulate.txt"; fail "apt cannot resolve the package's dependencies"; }
  step "apt-get install --simulate: dependencies resolve ($(grep -c '^Inst' "$work/apt-simulate.txt") to install)"
else
  step "apt-get install --simulate skipped: no apt lists (run apt-get update)"
fi

[ "$mode" = "--chroot" ] || { step "PASS (dpkg -x root)"; exit 0; }

# A fresh Debian 12: debootstrap's minbase, cached; a copy of it per run.
[ "$(id -u)" -eq 0 ] || fail "--chroot needs root"
command -v debootstrap >/dev/null || fail "--chroot needs debootstrap (apt-get install debootstrap)"
mirror="$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/debian.sources 2>/dev/null | head -1)"
mirror="${mirror:-http://deb.debian.org/debian}"
base="$build/package/bookworm-base"
if [ ! -f "$base/.complete" ]; then
  step "debootstrap --variant=minbase bookworm from $mirror (once; cached in $base)"
  rm -rf "$base"
  debootstrap --variant=minbase bookworm "$base" "$mirror" >"$work/debootstrap.log" 2>&1 ||
    { tail -20 "$work/debootstrap.log"; fail "debootstrap"; }
  touch "$base/.complete"
fi
chroot_dir="$work/chroot"
step "copying the base root"
cp -a "$base" "$chroot_dir"
cp /etc/resolv.conf "$chroot_dir/etc/resolv.conf"
cp "$deb" "$chroot_dir/tmp/"
mount -t proc proc "$chroot_dir/proc"
trap 'umount "$chroot_dir/proc" 2>/dev/null || true' EXIT
step "apt-get install ./$(basename "$deb") in the chroot (dependencies from $mirror)"
chroot "$chroot_dir" /bin/sh -c "apt-get update -q && DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -q --no-install-recommends /tmp/$(basename "$deb")" \
  >"$work/chroot-install.log" 2>&1 || { tail -30 "$work/chroot-install.log"; fail "apt in the chroot"; }
mkdir -p "$chroot_dir/tmp/run"
(run_installed "$chroot_dir/tmp/run" /tmp/run chroot "$chroot_dir" env -u AIR_RESOURCE_DIR \
  HOME=/tmp/run sh -c 'cd /tmp/run && exec /usr/bin/air "$@"' air) || fail "in the chroot"
umount "$chroot_dir/proc"
trap - EXIT
rm -rf --one-file-system "$chroot_dir"  # the cached base stays
step "PASS (dpkg -x root and debootstrap chroot)"
