# Sourced by the shell tests: dsr_lease_domain, from launch/lib.sh.
# shellcheck source=../../launch/lib.sh
. "$(cd "$(dirname "${BASH_SOURCE[0]}")/../../launch" && pwd)/lib.sh"
