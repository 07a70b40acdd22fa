"""The files: GL lighting documents (export, import, apply), GL programs, glTF."""
