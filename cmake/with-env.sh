#!/bin/sh
# with-env.sh ENV_SH COMMAND [ARGS...]: runs COMMAND in the environment set up by ENV_SH
# (build/env.sh), so that tests exercise exactly what users get from `. build/env.sh`.
set -e
env_sh=$1
shift
. "$env_sh"
exec "$@"
