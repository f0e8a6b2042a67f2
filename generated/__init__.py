"""Generated kernel modules (do not edit; run `pipsym derive`)."""
