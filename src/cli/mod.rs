//! The subcommands of the `pathcuts` binary.
