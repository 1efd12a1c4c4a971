"""Design files (TOML): strict reading, unit conversion, one schema per job.

``common`` holds the strict reader and the path specification shared by every
design type; ``synth`` (four-bar synthesis) and ``robot`` (cyclic robot) hold
the schemas.  Every length in a file is in its ``length_unit``; everything
returned is SI.
"""
