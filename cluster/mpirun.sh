#!/usr/bin/env bash
# mpirun with the flags this machine needs (--allow-run-as-root as root, --oversubscribe when more
# ranks are asked than there are cores) and a clean stop on a signal.
# Usage: cluster/mpirun.sh -np N PROGRAM [ARGS...]
#
# Stopping a run: send SIGTERM, SIGINT (Ctrl-C), SIGHUP or SIGUSR1 to this script. It sends SIGUSR1
# to mpirun, which forwards it to every rank; lbdem finishes its step, writes a checkpoint and
# exits 5, and so does this script. Open MPI 4.1's mpirun cannot do this by itself: on SIGTERM or
# SIGINT it aborts the job (SIGCONT, then SIGTERM after odls_base_sigkill_timeout seconds, then
# SIGKILL) and always exits 1, and on a second one within 5 s it exits at once, leaving the
# ranks to be killed (orte/mca/ess/hnp/ess_hnp_module.c, clean_abort); SIGTERM and SIGINT cannot
# be added to ess_base_forward_signals. SIGUSR1 is forwarded reliably; one that arrives before the
# ranks exist is lost, so it is sent again every LBDEM_RESEND seconds (default 2) until mpirun ends
# (lbdem ignores the repeats). A rank that gets SIGUSR1 before its main() has installed lbdem's
# handler (while the loader maps its libraries) dies of it, so the first one waits until every
# process mpirun has started catches SIGUSR1 (SigCgt in /proc), at most LBDEM_FIRST_SIGNAL_MS
# (default 2000) after mpirun started. If a SIGTERM reaches mpirun itself anyway (a batch system
# signalling every process), the ranks have odls_base_sigkill_timeout x 2 seconds (default 1 x 2) before
# mpirun's SIGKILL; OMPI_MCA_odls_base_sigkill_timeout=20 gives them more, but then mpirun waits
# that long after every non-zero exit (2 x 20 s for a refused scene), so it is not set here.
set -uo pipefail
args=()
np=1
while [ $# -gt 0 ]; do
  case "$1" in
    -np|-n) np="$2"; args+=("$1" "$2"); shift 2 ;;
    *) break ;;
  esac
done
flags=()
[ "$(id -u)" -eq 0 ] && flags+=(--allow-run-as-root)
[ "$np" -gt "$(nproc)" ] && flags+=(--oversubscribe)

set -m  # mpirun in a process group of its own: a Ctrl-C on the terminal reaches this script only
started=$(date +%s%N)
mpirun "${flags[@]}" "${args[@]}" "$@" </dev/null &
pid=$!
set +m
sent=0
ranks_catch_usr1() {  # mpirun has children and each has a handler for SIGUSR1 (bit 10 of SigCgt)
  local kids c mask
  kids=$(cat /proc/"$pid"/task/*/children 2>/dev/null)
  [ -n "$kids" ] || return 1
  for c in $kids; do
    mask=$(sed -n 's/^SigCgt:[[:space:]]*//p' /proc/"$c"/status 2>/dev/null)
    [ -n "$mask" ] && (( (16#$mask >> 9) & 1 )) || return 1
  done
}
forward() {
  [ "$sent" = 1 ] && return
  sent=1
  local deadline=$(( started + ${LBDEM_FIRST_SIGNAL_MS:-2000} * 1000000 ))
  until ranks_catch_usr1 || [ "$(date +%s%N)" -ge "$deadline" ]; do sleep 0.05; done
  kill -USR1 "$pid" 2>/dev/null
  ( while sleep "${LBDEM_RESEND:-2}"; kill -0 "$pid" 2>/dev/null; do kill -USR1 "$pid" 2>/dev/null; done ) \
    </dev/null >/dev/null 2>&1 &
  resender=$!
}
resender=
trap forward TERM INT HUP USR1
while :; do
  wait "$pid"
  rc=$?
  # a trapped signal interrupts wait with a status above 128 while mpirun still runs
  if [ "$rc" -gt 128 ] && kill -0 "$pid" 2>/dev/null; then continue; fi
  break
done
if [ "$rc" -gt 128 ]; then  # interrupted just as mpirun ended: its status is still to be collected
  wait "$pid" 2>/dev/null
  r2=$?
  [ "$r2" -ne 127 ] && rc=$r2
fi
[ -n "$resender" ] && kill "$resender" 2>/dev/null
exit "$rc"
