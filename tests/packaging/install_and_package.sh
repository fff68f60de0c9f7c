#!/usr/bin/env bash
# Installs the build into a temporary prefix, runs the installed programs, validates the desktop
# integration, builds the .deb and checks its dependencies. usage: install_and_package.sh BUILD_DIR
set -euo pipefail
build=$1
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix/usr" > /dev/null
# Through a file: grep -q stops reading at the first match, and the rest of the help would then
# end weft-cli with SIGPIPE (a failure under pipefail).
"$prefix/usr/bin/weft-cli" --help > "$prefix/help.txt"
grep -q "render CLIP" "$prefix/help.txt"
QT_QPA_PLATFORM=offscreen "$prefix/usr/bin/weft" --version | grep -q "Weft"
test -f "$prefix/usr/share/weft/textures/checks.png"
test -f "$prefix/usr/share/weft/clips/default/clip.json"
test -f "$prefix/usr/share/applications/io.github.weft.Weft.desktop"
test -f "$prefix/usr/share/icons/hicolor/scalable/apps/io.github.weft.Weft.svg"
test -f "$prefix/usr/share/mime/packages/io.github.weft.Weft.xml"
appstreamcli validate --no-net "$prefix/usr/share/metainfo/io.github.weft.Weft.metainfo.xml"
"$prefix/usr/bin/weft-cli" info "$prefix/usr/share/weft/clips/default" | grep -q "no problems found"
(cd "$build" && cpack -G DEB -B "$prefix/deb" > /dev/null)
deb=$(ls "$prefix"/deb/weft_*.deb)
dpkg-deb --info "$deb" | tee "$prefix/info.txt" | grep -E "^ (Package|Version|Depends):"
grep -q "Depends:.*libtorch1.13.*libqt6widgets6" "$prefix/info.txt"
dpkg-deb --contents "$deb" > "$prefix/contents.txt"
grep -q "usr/bin/weft-cli" "$prefix/contents.txt"
echo "install and package: ok"
