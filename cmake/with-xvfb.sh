#!/bin/sh
# with-xvfb.sh COMMAND [ARGS...]: runs COMMAND with DISPLAY set to a virtual X server of its own,
# for the tests whose ParaView render windows are X windows, also offscreen.
#
# -noreset: by default an X server resets when its last client disconnects, and a connection
# attempted during the reset is refused. A test that closes its first connection and opens a render
# window soon after then aborts with VTK's "bad X server connection" (reproduced under CPU load:
# 5 failures in 5 runs without -noreset, none in 6 with it). And not xvfb-run: its -a guesses a
# free display number from the lock files before starting Xvfb there; Xvfb -displayfd binds the
# first free display itself and writes its number only once it accepts connections.
set -u
dir=$(mktemp -d) || exit 1
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp -noreset 3>"$dir/display" 2>"$dir/log" &
server=$!
stop() {
    kill "$server" 2>/dev/null
    wait "$server" 2>/dev/null
    rm -rf "$dir"
}
trap 'stop; exit 130' INT
trap 'stop; exit 143' TERM
number=""
for _ in $(seq 300); do  # up to 30 s
    number=$(tr -dc '0-9' <"$dir/display")
    [ -n "$number" ] && break
    if ! kill -0 "$server" 2>/dev/null; then
        echo "with-xvfb.sh: Xvfb did not start:" >&2
        cat "$dir/log" >&2
        rm -rf "$dir"
        exit 1
    fi
    sleep 0.1
done
if [ -z "$number" ]; then
    echo "with-xvfb.sh: Xvfb gave no display within 30 s" >&2
    stop
    exit 1
fi
DISPLAY=":$number" "$@"
status=$?
stop
exit "$status"
