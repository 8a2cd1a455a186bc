#!/usr/bin/env bash
# The newcomer's path on a machine that has nothing installed: makes a clean
# Debian 12 root with mmdebstrap (--variant=apt: essential packages and apt,
# nothing else), copies a `git clone` of this repository's committed HEAD into
# it, and runs exactly the README's two fresh-machine commands there through
# chroot. Fails if either command fails, if the first did not bake every
# example's outputs into out/examples/, or if it did not put texbake on PATH.
#
# Needs root (mmdebstrap, mount, chroot) and Debian's package archive.
# The root is cached as a tarball in $TEXBAKE_ROOT_CACHE (default
# /var/cache/texbake/, outside the repository), so a second run skips the
# download; with no cache it makes one. Uncommitted changes are not checked:
# a user's clone does not have them either.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
say() { echo "fresh-machine-check: $*"; }
die() { echo "fresh-machine-check: FAILED: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || die "needs root (mmdebstrap, mount and chroot); run it as root or with sudo"
if ! command -v mmdebstrap >/dev/null; then
  say "installing mmdebstrap"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends mmdebstrap >/dev/null
fi
command -v mmdebstrap >/dev/null || die "mmdebstrap is not installed and could not be installed"

t_start=$(date +%s)
cache=${TEXBAKE_ROOT_CACHE:-/var/cache/texbake}
tarball="$cache/bookworm-apt.tar"
mkdir -p "$cache"
if [ ! -f "$tarball" ] || [ ! -s "$tarball" ]; then
  # The same Debian mirror as this machine's apt sources (their Debian
  # entries only); mmdebstrap's own default where the host has none.
  mirrors=()
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    grep -Eq '^[^#]*(deb|URIs:).*/debian(-security)?/?( |$)' "$f" && grep -q bookworm "$f" && mirrors+=("$f")
  done
  say "making a clean Debian 12 root (mirrors: ${mirrors[*]:-mmdebstrap default})"
  rm -rf "$tarball.part"
  mmdebstrap --quiet --variant=apt --format=tar bookworm "$tarball.part" "${mirrors[@]}" || die "mmdebstrap failed"
  mv "$tarball.part" "$tarball"
else
  say "using the cached root $tarball"
fi

root=$(mktemp -d /var/tmp/texbake-fresh.XXXXXX)
cleanup() {
  local rc=$?
  # Nothing may outlive the check inside the root (a test it started, say).
  for p in /proc/[0-9]*; do
    [ "$(readlink "$p/root" 2>/dev/null)" = "$root" ] && kill -9 "${p#/proc/}" 2>/dev/null
  done
  sleep 0.5
  for m in "$root/dev" "$root/proc"; do
    mountpoint -q "$m" 2>/dev/null && umount -l "$m"
  done
  rm -rf --one-file-system "$root"
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM
tar -C "$root" -xf "$tarball"
cp /etc/resolv.conf "$root/etc/resolv.conf"
# mmdebstrap's root has no /etc/hosts, which every installed Debian has (the
# installer writes it): without it "localhost" does not resolve, and
# Selenium reaches its chromedriver at localhost.
[ -f "$root/etc/hosts" ] || printf '127.0.0.1\tlocalhost\n::1\tlocalhost ip6-localhost ip6-loopback\n' > "$root/etc/hosts"
mount -t proc proc "$root/proc"
mount --bind /dev "$root/dev"
git clone -q "$repo" "$root/root/texbake"
say "HEAD $(git -C "$root/root/texbake" log -1 --format='%h %s')"
t_root=$(date +%s)
say "root ready in $((t_root - t_start)) s"

# The README's first fenced block starts with the two commands.
mapfile -t cmds < <(awk '/^```/{n++; next} n==1' "$root/root/texbake/README.md" | grep -v '^\s*$' | head -2)
[ ${#cmds[@]} -eq 2 ] || die "README.md does not start with two commands"

inroot() {
  chroot "$root" /usr/bin/env -i HOME=/root TERM=dumb LANG=C.UTF-8 \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    bash -c "cd /root/texbake && $1"
}
for i in 0 1; do
  say "running: ${cmds[$i]}"
  t0=$(date +%s)
  # In the background and waited for, so an interrupt reaches the trap at once.
  inroot "${cmds[$i]}" > "$root/cmd$i.log" 2>&1 &
  wait $! || { tail -40 "$root/cmd$i.log" >&2; die "\"${cmds[$i]}\" failed"; }
  tail -3 "$root/cmd$i.log"
  say "command $((i + 1)) passed in $(( $(date +%s) - t0 )) s"
  if [ $i -eq 0 ]; then
    # Every output file the example graphs name must have been baked.
    missing=0 count=0
    for g in "$root"/root/texbake/data/examples/*.json; do
      for f in $(grep -o '"file" *: *"[^"]*"' "$g" | sed 's/.*"\([^"]*\)"$/\1/'); do
        count=$((count + 1))
        [ -s "$root/root/texbake/out/examples/$f" ] || { echo "  missing out/examples/$f (from $g)" >&2; missing=$((missing + 1)); }
      done
    done
    [ $missing -eq 0 ] || die "the first command did not bake $missing of the examples' $count outputs"
    say "the first command baked all $count example outputs"
    inroot 'command -v texbake && texbake --version' || die "the first command did not put texbake on PATH"
    inroot 'cd / && python3 -c "import texbake, numpy; print(texbake.__file__, texbake.__version__)"' ||
      die "the first command did not install the Python module where python3 imports it"
  fi
done
say "passed in $(( $(date +%s) - t_start )) s"
