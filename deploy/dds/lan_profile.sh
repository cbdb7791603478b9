#!/bin/sh
# lan_profile.sh TEMPLATE OWN_ADDRESS PEER_ADDRESS... — prints the LAN profile (fastdds_lan.xml)
# for one robot host: its own address in place of 192.168.1.0, and one discovery peer locator per
# robot host between the nadine:peers markers. Used by tools/hosts/nadine-hosts and
# deploy/docker/nadine-lan-host; on real machines run it once per host.
set -eu
[ $# -ge 3 ] || { echo "usage: lan_profile.sh TEMPLATE OWN_ADDRESS PEER_ADDRESS..." >&2; exit 2; }
template=$1; own=$2; shift 2
grep -q '<!-- nadine:peers -->' "$template" && grep -q '<address>192.168.1.0</address>' "$template" ||
  { echo "lan_profile.sh: $template has lost its placeholders (192.168.1.0, nadine:peers)" >&2; exit 2; }
for address in "$own" "$@"; do
  case "$address" in
    *[!0-9.]* | '') echo "lan_profile.sh: '$address' is not an IPv4 address" >&2; exit 2 ;;
  esac
done
awk -v own="$own" -v peers="$*" '
  /<!-- nadine:peers -->/ {
    print
    n = split(peers, list, " ")
    for (i = 1; i <= n; i++) printf "            <locator><udpv4><address>%s</address></udpv4></locator>\n", list[i]
    skipping = 1
    next
  }
  /<!-- \/nadine:peers -->/ { skipping = 0 }
  skipping { next }
  { gsub(/<address>192\.168\.1\.0<\/address>/, "<address>" own "</address>"); print }
' "$template"
