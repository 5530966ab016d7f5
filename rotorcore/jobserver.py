"""A preloaded interpreter for the study's jobs on one machine (``python -m rotorcore.jobserver``).

Every job of the study is a fresh ``python -m rotorcore.cli VERB ...`` process.  Before it
computes anything such a process spends about 1 s on the same work: the imports (numpy,
numba, scipy, h5py, jsonschema and rotorcore's own modules) and loading the cached machine
code of its numba kernels (docs/performance.md, "Fifth round, fixed cost").  Over the 585
jobs of the quick study that is a fifth of its CPU time.

With a job server that work is done once:

- ``python -m rotorcore.jobserver run -- CMD ...`` starts a server, runs ``CMD`` (``make run``
  runs Snakemake this way) with ``ROTORCORE_JOBSERVER`` set to the server's socket, and stops
  the server when ``CMD`` ends, with ``CMD``'s exit status.
- The server imports every rotorcore module and loads the cached code of the serial numba
  kernels, then waits on a Unix socket.
- A job's ``python -m rotorcore.cli ...`` that finds ``ROTORCORE_JOBSERVER`` in its
  environment (:func:`forward`) sends the server its arguments, working directory,
  environment, umask and its standard input, output and error (the file descriptors
  themselves, ``SCM_RIGHTS``).  The server forks a child that takes them over and runs
  :func:`rotorcore.cli.main` exactly as the job's process would have, and the job's process
  exits with the child's status.  The child's output goes to the job's own streams (its log
  file), and a job killed by Snakemake kills its child.
- Where the server cannot be reached (no server, another machine of a cluster, a server
  that has stopped) or its code is stale (a rotorcore source file changed after it started),
  the job runs in its own process as before.

What a child computes is what the process would compute: the same code, arguments,
environment and thread count (``NUMBA_NUM_THREADS`` of the job, set in the child); the
server runs no analysis itself, so every child starts from the state right after the
imports.  The parallel numba kernels are not preloaded: loading one starts numba's thread
pool, which a forked child would not inherit.  What differs is what the operating system
sees: a job's process tree holds only the forwarding process, so Snakemake's benchmark
files give the jobs' wall time correctly but not their CPU time or memory (the server's
children are not descendants of the job).
"""

from __future__ import annotations

import json
import os
import socket
import struct
import sys

#: Environment variable holding the server's socket path.
ENV = "ROTORCORE_JOBSERVER"
_HEADER = struct.Struct("!Q")
_STATUS = struct.Struct("!i")


# ----------------------------------------------------------------------------- the client
def forward(args, path=None):
    """Run ``rotorcore.cli`` with ``args`` in the job server; its exit status, or None.

    None means the server could not take the job (none reachable at ``path``, default
    ``$ROTORCORE_JOBSERVER``, or its code is stale): the caller runs the job itself.
    """
    path = path or os.environ.get(ENV)
    if not path:
        return None
    try:
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        sock.connect(path)
    except OSError:
        return None
    with sock:
        req = json.dumps(
            {
                "args": list(args),
                "cwd": os.getcwd(),
                "env": dict(os.environ),
                "umask": _umask(),
            }
        ).encode()
        try:
            socket.send_fds(sock, [_HEADER.pack(len(req)) + req], [0, 1, 2])
            ok = _recv_exact(sock, 1)
        except OSError:
            return None
        if ok != b"Y":  # stale code or refused: run here
            return None
        # the job's status when the child ends (the connection stays open while it runs;
        # if this process is killed, the server sees the connection close and kills it)
        try:
            data = _recv_exact(sock, _STATUS.size)
        except OSError:
            data = b""
        if len(data) != _STATUS.size:
            print("rotorcore: the job server stopped while running the job", file=sys.stderr)
            return 1
        return _STATUS.unpack(data)[0]


def _umask():
    m = os.umask(0)
    os.umask(m)
    return m


def _recv_exact(sock, n):
    buf = b""
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            break
        buf += chunk
    return buf


# ----------------------------------------------------------------------------- the server
def source_signature(root=None):
    """(count, newest mtime in ns) of rotorcore's ``.py`` files: a change means stale code."""
    root = root or os.path.dirname(os.path.abspath(__file__))
    n, newest = 0, 0
    for d, _, files in os.walk(root):
        for f in files:
            if f.endswith(".py"):
                n += 1
                newest = max(newest, os.stat(os.path.join(d, f)).st_mtime_ns)
    return n, newest


def preload():
    """Import every rotorcore module and load the serial numba kernels' cached code.

    Returns the names of the kernels loaded.
    """
    import importlib
    import pkgutil

    os.environ.setdefault("MPLBACKEND", "Agg")
    import rotorcore
    from rotorcore.cli import build_parser

    build_parser()
    for mod in pkgutil.walk_packages(rotorcore.__path__, "rotorcore."):
        if mod.name.endswith("__main__") or mod.name == __name__:
            continue
        try:
            importlib.import_module(mod.name)
        except Exception:  # an optional dependency missing: the job imports it itself
            continue
    return _load_serial_kernels()


def _load_serial_kernels():
    from numba.core.registry import CPUDispatcher

    loaded = []
    for name, mod in list(sys.modules.items()):
        if not name.startswith("rotorcore.kernels") or mod is None:
            continue
        for attr, obj in vars(mod).items():
            if not isinstance(obj, CPUDispatcher) or obj.targetoptions.get("parallel"):
                continue
            cache = getattr(obj, "_cache", None)
            impl = getattr(cache, "_cache_file", None)
            if impl is None:
                continue
            try:
                sigs = [key[0] for key in impl._load_index()]
            except Exception:
                continue
            for sig in sigs:
                try:
                    obj.compile(sig)
                    loaded.append(f"{name}.{attr}{sig}")
                except Exception:
                    continue
    return loaded


def serve(path, ready_fd=None, log_path=None):
    """Serve jobs on the Unix socket ``path`` until SIGTERM (see the module docstring).

    With ``log_path``, one JSON line per job: its arguments, exit status, wall time,
    CPU time (user + system) and peak resident memory, from ``wait4``.
    """
    import selectors
    import signal
    import time

    preload()
    signature = source_signature()
    sys.stdout.flush()
    sys.stderr.flush()
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    if os.path.exists(path):
        os.unlink(path)
    listener.bind(path)
    listener.listen(64)
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    signal.set_wakeup_fd(wake_w)
    signal.signal(signal.SIGCHLD, lambda *a: None)
    stop = []
    signal.signal(signal.SIGTERM, lambda *a: stop.append(1))
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the wrapper stops the server
    sel = selectors.DefaultSelector()
    sel.register(listener, selectors.EVENT_READ, "listen")
    sel.register(wake_r, selectors.EVENT_READ, "wake")
    children = {}  # pid -> (connection, (arguments, working directory), start time)
    log = open(log_path, "a") if log_path else None
    if ready_fd is not None:
        os.write(ready_fd, b"ready\n")
        os.close(ready_fd)
    try:
        while not stop:
            for key, _ in sel.select(timeout=1.0):
                if key.data == "listen":
                    conn, _ = listener.accept()
                    pid, args = _start(conn, listener, children, wake_r, wake_w, signature)
                    if pid:
                        children[pid] = (conn, args, time.monotonic())
                        sel.register(conn, selectors.EVENT_READ, pid)
                    else:
                        conn.close()
                elif key.data == "wake":
                    try:
                        os.read(wake_r, 4096)
                    except BlockingIOError:
                        pass
                else:  # the client's connection: closed means the job was killed
                    pid = key.data
                    if pid in children:
                        try:
                            data = children[pid][0].recv(1)
                        except OSError:
                            data = b""
                        if not data:
                            _kill(pid)
            _reap(children, sel, log)
    finally:
        for pid in list(children):
            _kill(pid)
        for pid in list(children):
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
        listener.close()
        if log is not None:
            log.close()
        try:
            os.unlink(path)
        except FileNotFoundError:
            pass


def _kill(pid):
    import signal

    try:
        os.kill(pid, signal.SIGTERM)
    except ProcessLookupError:
        pass


def _reap(children, sel, log=None):
    import time

    while children:
        try:
            pid, status, ru = os.wait4(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        conn, (args, cwd), t0 = children.pop(pid, (None, (None, None), None))
        if conn is None:
            continue
        code = os.waitstatus_to_exitcode(status)
        if code < 0:  # killed by a signal, as a shell reports it
            code = 128 - code
        if log is not None:
            rec = {
                "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                "args": args,
                "cwd": cwd,
                "status": code,
                "wall_s": round(time.monotonic() - t0, 3),
                "cpu_s": round(ru.ru_utime + ru.ru_stime, 3),
                "max_rss_mb": round(ru.ru_maxrss / 1024, 1),
            }
            log.write(json.dumps(rec) + "\n")
            log.flush()
        sel.unregister(conn)
        try:
            conn.sendall(_STATUS.pack(code))
        except OSError:
            pass
        conn.close()


def _start(conn, listener, children, wake_r, wake_w, signature):
    """Read one request; fork its child: (pid, arguments), pid 0 when the job was refused."""
    try:
        msg, fds, _, _ = socket.recv_fds(conn, 1 << 16, 3)
        if len(fds) != 3 or len(msg) < _HEADER.size:
            raise OSError("malformed request")
        (n,) = _HEADER.unpack(msg[: _HEADER.size])
        body = msg[_HEADER.size :]
        if len(body) < n:
            body += _recv_exact(conn, n - len(body))
        req = json.loads(body)
    except (OSError, ValueError):
        for fd in locals().get("fds", ()):
            os.close(fd)
        return 0, None
    if source_signature() != signature:
        conn.sendall(b"N")
        for fd in fds:
            os.close(fd)
        return 0, None
    conn.sendall(b"Y")
    pid = os.fork()
    if pid:
        for fd in fds:
            os.close(fd)
        return pid, (req["args"], req["cwd"])
    # the child: the job's process, from here on
    code = 1
    try:
        import signal

        signal.set_wakeup_fd(-1)
        for sig in (signal.SIGCHLD, signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, signal.SIG_DFL)
        listener.close()
        for c, _, _ in children.values():
            c.close()
        conn.close()
        os.close(wake_r)
        os.close(wake_w)
        for i, fd in enumerate(fds):
            os.dup2(fd, i)
            os.close(fd)
        os.chdir(req["cwd"])
        os.environ.clear()
        os.environ.update(req["env"])
        os.environ.pop(ENV, None)
        os.umask(req["umask"])
        _set_threads()
        sys.argv = ["rotorcore", *req["args"]]
        from rotorcore.cli import main

        code = int(main(req["args"]) or 0)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:
        import traceback

        traceback.print_exc()
        code = 1
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def _set_threads():
    """numba's settings of the job, read from its environment as a fresh process reads them.

    numba reads its ``NUMBA_*`` variables at import (the server's) and again at every
    compilation, where a changed ``NUMBA_NUM_THREADS`` after the thread pool was launched is
    an error; the pool's size is fixed at the import of its module.  The child re-reads them
    before anything launches the pool (the server never does), and sizes the pool by the
    job's ``NUMBA_NUM_THREADS``.
    """
    from numba.core import config
    from numba.np.ufunc import parallel

    if parallel._is_initialized:  # the server ran a parallel kernel: not fork-safe
        raise RuntimeError("numba's thread pool was launched in the job server")
    config.reload_config()
    parallel.NUM_THREADS = parallel.get_thread_count()


# ----------------------------------------------------------------------------- the wrapper
def start(path, log_path=None, env=None):
    """Start ``python -m rotorcore.jobserver serve path`` and wait until it serves.

    ``env`` (default this process's) is the server's environment without
    ``NUMBA_NUM_THREADS`` (numba's default, every core: each child sets its job's) and with
    one BLAS thread unless it says otherwise.  Returns ``(process, ready)``, ``ready`` False
    when the server stopped before serving.
    """
    import subprocess

    env = dict(os.environ if env is None else env)
    env.pop("NUMBA_NUM_THREADS", None)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    r, w = os.pipe()
    cmd = [sys.executable, "-m", "rotorcore.jobserver", "serve", path, "--ready-fd", str(w)]
    if log_path:
        os.makedirs(os.path.dirname(os.path.abspath(log_path)), exist_ok=True)
        cmd += ["--log", os.path.abspath(log_path)]
    server = subprocess.Popen(cmd, env=env, pass_fds=(w,), stdin=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r, "rb") as f:
        ready = f.readline().strip() == b"ready"
    return server, ready


def run(command, log_path=None):
    """Start a server, run ``command`` with ``ROTORCORE_JOBSERVER`` set, stop the server.

    Returns ``command``'s exit status.  When the server does not start, ``command`` runs
    without it.
    """
    import shutil
    import signal
    import subprocess
    import tempfile

    tmp = tempfile.mkdtemp(prefix="rotorcore-js-")
    path = os.path.join(tmp, "socket")
    server, ready = start(path, log_path)
    job_env = dict(os.environ)
    if ready:
        job_env[ENV] = path
    else:
        print(
            "rotorcore: the job server did not start; jobs run in their own processes",
            file=sys.stderr,
        )
    try:
        proc = subprocess.Popen(command, env=job_env)
        # Ctrl-C reaches the command (the terminal's process group): wait for it to stop
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        while True:
            try:
                return proc.wait()
            except KeyboardInterrupt:
                continue
    finally:
        server.terminate()
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
        shutil.rmtree(tmp, ignore_errors=True)


def _main(argv=None):
    import argparse

    p = argparse.ArgumentParser(
        prog="python -m rotorcore.jobserver", description=__doc__.split("\n")[0]
    )
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("serve", help="serve jobs on a Unix socket until SIGTERM")
    s.add_argument("socket")
    s.add_argument("--ready-fd", type=int, default=None, help=argparse.SUPPRESS)
    s.add_argument("--log", default=None, help="one JSON line per job (CPU time, memory)")
    r = sub.add_parser("run", help="run a command with a job server for its rotorcore jobs")
    r.add_argument("--log", default=None, help="the server's job log (JSON lines)")
    r.add_argument("command", nargs=argparse.REMAINDER)
    a = p.parse_args(argv)
    if a.cmd == "serve":
        serve(a.socket, a.ready_fd, a.log)
        return 0
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    if not cmd:
        p.error("run: no command")
    return run(cmd, a.log)


if __name__ == "__main__":
    sys.exit(_main())
