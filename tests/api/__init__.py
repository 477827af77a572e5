"""Tests of the lab's web service (`lightlab.api`), mirroring its layout."""
