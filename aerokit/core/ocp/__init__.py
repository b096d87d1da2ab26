"""The optimal control problem: the paper's equations, the variable layout, the mesh, the
transcription, the assembler, the stage-function NLP, the initial guess, warm start and checks.
Imports contract, host, config and results."""
