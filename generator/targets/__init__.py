"""One folder per target: its Target description, its printer and its templates.

Each ``generator/targets/<name>/`` package defines ``TARGET`` (a generator.target.Target);
the generator finds every folder (generator.target.discover), so adding a target is adding
its folder.  See README.md in this folder for the steps.
"""
