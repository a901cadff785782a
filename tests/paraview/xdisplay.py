"""A display for pvpython to render on: $DISPLAY when there is one, else a virtual screen of Xvfb
(the tests under tests/paraview share it)."""
import os
import select
import shutil
import subprocess


def virtual_display(log_dir, check):
    """Returns (env, server): the environment to run pvpython in and the Xvfb process to terminate
    after (None when $DISPLAY is set). (None, None) when there is no display and no Xvfb (the
    caller skips the rendering); (None, True) when Xvfb did not start (reported through check)."""
    xvfb = shutil.which("Xvfb")
    if not os.environ.get("DISPLAY") and not xvfb:
        print("skip  rendering: no X display and no Xvfb (apt-get install xvfb; .ci/run installs it)")
        return None, None
    env, server = dict(os.environ), None
    if not os.environ.get("DISPLAY"):
        # a virtual screen of 24 bits on a free display number it names when ready; -noreset, or a
        # client that connects as another leaves may find the server resetting (2 of 4 pvpython
        # runs under xvfb-run failed here with "bad X server connection" without it, 0 of 5 with it)
        r, w = os.pipe()
        log = open(os.path.join(log_dir, "xvfb.log"), "w+")
        server = subprocess.Popen([xvfb, "-displayfd", str(w), "-screen", "0", "1280x1024x24", "-nolisten", "tcp",
                                   "-noreset"], pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=log)
        os.close(w)
        number = b""
        while not number.endswith(b"\n"):  # the number, then a newline: a second write (closing the
            ready, _, _ = select.select([r], [], [], 60)  # pipe before it is a fatal error for Xvfb)
            chunk = os.read(r, 32) if ready else b""
            if not chunk:
                break
            number += chunk
        os.close(r)
        number = number.decode().strip()
        if not number:
            server.kill()
            server.wait()
            log.seek(0)
            check(False, "Xvfb started (it named no display within 60 s): " + log.read()[-300:])
            return None, True
        env["DISPLAY"] = ":" + number
    return env, server
