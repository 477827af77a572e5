"""Reading a multipart/form-data body with the service's limits and error messages."""

from __future__ import annotations

from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from starlette.datastructures import FormData, UploadFile
from starlette.formparsers import MultiPartException, MultiPartParser
from starlette.requests import Request

from ..errors import ApiError

CHUNK = 1 << 20


def multipart_body(properties: dict[str, Any], required: list[str],
                   encoding: dict[str, Any] | None = None) -> dict[str, Any]:
    """The `openapi_extra` documenting a required multipart/form-data body (routes read the form
    themselves, with the service's limits, so FastAPI cannot describe it on its own)."""
    media: dict[str, Any] = {"schema": {"type": "object", "required": required, "properties": properties}}
    if encoding is not None:
        media["encoding"] = encoding
    return {"requestBody": {"required": True, "content": {"multipart/form-data": media}}}


class _TextCheckingParser(MultiPartParser):
    """Starlette's parser, except that a text field that is not text in the form's charset (UTF-8 unless
    the Content-Type says otherwise) is refused, where Starlette would read it as Latin-1 without a word
    (a scene that is not UTF-8 would then be refused for a garbled value instead of for what it is)."""

    def on_part_end(self) -> None:
        part = self._current_part
        if part.file is None:
            try:
                bytes(part.data).decode(self._charset)
            except UnicodeDecodeError as exc:
                raise _NotText(part.field_name, self._charset, exc.start) from None
        super().on_part_end()


class _NotText(MultiPartException):
    def __init__(self, field: str, charset: str, byte: int) -> None:
        super().__init__(f"the field {field!r:.60} is not {charset} text (byte {byte})")
        self.field, self.charset, self.byte = field, charset, byte


def is_multipart(request: Request) -> bool:
    return request.headers.get("content-type", "").lower().startswith("multipart/form-data")


@asynccontextmanager
async def read_form(request: Request, *, expected: str, max_part_bytes: int) -> AsyncIterator[FormData]:
    """`async with read_form(...) as form`: the form, or 400 saying what the body should be.

    The form is closed on leaving (its spooled temporary files with it), answer or error.
    """
    if not is_multipart(request):
        raise ApiError(400, f"the body must be multipart/form-data with {expected}")
    parser = _TextCheckingParser(request.headers, request.stream(), max_files=4, max_fields=8,
                                 max_part_size=max_part_bytes)
    try:
        form = await parser.parse()
    except _NotText as exc:
        what = "not valid JSON: not" if exc.field == "scene" else "not"  # the scene field holds JSON text
        charset = "UTF-8" if exc.charset == "utf-8" else exc.charset
        raise ApiError(400, f"{exc.field:.60}: {what} {charset} text (byte {exc.byte})", exc.field[:60]) from None
    except MultiPartException as exc:
        if exc.message.startswith("Part exceeded maximum size"):
            raise ApiError(413, f"a text field of the form is larger than the limit of {max_part_bytes} bytes "
                                f"(the form should hold {expected})") from None
        raise ApiError(400, f"the body is not readable multipart/form-data: {exc.message.rstrip('.')}; it "
                            f"should hold {expected}") from None
    try:
        yield form
    finally:
        await form.close()


def text_field(form: FormData, name: str, *, required: bool = True) -> str | None:
    value = form.get(name)
    if value is None:
        if required:
            raise ApiError(422, f"{name}: is required", name)
        return None
    if not isinstance(value, str):
        raise ApiError(422, f"{name}: must be a text field, not a file", name)
    return value


def file_field(form: FormData, name: str) -> UploadFile:
    value = form.get(name)
    if value is None:
        raise ApiError(422, f"{name}: is required (a file part)", name)
    if not isinstance(value, UploadFile):
        raise ApiError(422, f"{name}: must be a file part, not a text field", name)
    return value


async def read_limited(upload: UploadFile, name: str, limit: int) -> bytes:
    """The file's bytes; 413 past `limit`."""
    chunks: list[bytes] = []
    size = 0
    while chunk := await upload.read(CHUNK):
        size += len(chunk)
        if size > limit:
            raise ApiError(413, f"{name}: the file is larger than the limit of {limit} bytes", name)
        chunks.append(chunk)
    return b"".join(chunks)
