# tests/interp: registered here
