"""Run configurations (TOML) and atomic writers for the files a run produces."""

from hydrosleigh.io.config import (
    EXAMPLE,
    SHAPES,
    Config,
    ConfigError,
    RunSettings,
    load_config,
    load_config_document,
    load_config_text,
    read_points,
    run_summary,
    vortex_columns,
)
from hydrosleigh.io.files import (
    OUTPUT_FILES,
    OutputFolderBusy,
    atomic_write,
    jsonable,
    output_file,
    output_folder,
    write_csv,
    write_json,
    write_netcdf,
)

__all__ = [
    "EXAMPLE",
    "OUTPUT_FILES",
    "SHAPES",
    "Config",
    "ConfigError",
    "OutputFolderBusy",
    "RunSettings",
    "atomic_write",
    "jsonable",
    "load_config",
    "load_config_document",
    "load_config_text",
    "output_file",
    "output_folder",
    "read_points",
    "run_summary",
    "vortex_columns",
    "write_csv",
    "write_json",
    "write_netcdf",
]
