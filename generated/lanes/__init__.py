"""Generated lane modules (do not edit; run `pipsym derive`)."""
