"""quatspec's conformance tools: edge-case inputs, the high-precision reference, the vector
set computed from it, and runners that check any implementation against the vectors.

These tools read the spec and the vectors; neither the spec nor the generated code imports
them.
"""
