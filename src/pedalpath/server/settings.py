"""Settings of one server instance (limits, pool size); tests build their own."""

from __future__ import annotations

from dataclasses import dataclass

#: Largest request body accepted [bytes]; a larger one is answered 413.
MAX_BODY_BYTES = 2_000_000


@dataclass(frozen=True)
class Settings:
    """Limits of one app (see :func:`pedalpath.server.create_app`).

    Attributes
    ----------
    max_body_bytes : int
        Request bodies above this size are refused with 413 [bytes].
    workers : int
        Jobs running at once, each in its own worker process.
    queue_size : int
        Jobs that may wait for a worker; one more is refused with 429.
    job_time_limit : float
        A running job is stopped (its process terminated) after this long [s].
    job_ttl : float
        A finished job is kept this long, then dropped (404) [s].
    cancel_grace : float
        After ``DELETE``, how long a job may take to notice its cancel flag before its
        process is terminated [s].
    check_workers : int
        Processes answering robot checks and kinematics (0: the server's own threads).
    mp_context : str
        ``multiprocessing`` start method of the workers ("forkserver", "spawn", "fork").
    """

    max_body_bytes: int = MAX_BODY_BYTES
    workers: int = 2
    queue_size: int = 8
    job_time_limit: float = 600.0
    job_ttl: float = 1800.0
    cancel_grace: float = 0.5
    check_workers: int = 2
    mp_context: str = "forkserver"
