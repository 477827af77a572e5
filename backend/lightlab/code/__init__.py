"""A scene as the OpenGL 1.x program that draws it, and such a program read back into a scene."""

from .csource import Fold, NumberSpan
from .program import Program, write_program
from .reader import CodeError, read_program

__all__ = ["CodeError", "Fold", "NumberSpan", "Program", "read_program", "write_program"]
