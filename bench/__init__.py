"""`python -m bench`: quatspec's generated code side by side with the libraries users
compare it to.  Every figure is a ratio against anchors measured in the same
run on the same machine; nothing here asserts a time."""
