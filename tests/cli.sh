#!/bin/sh
# CLI tests: placeholder until the catalogue lands.
exit 0
