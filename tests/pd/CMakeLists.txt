# tests/pd: registered here
