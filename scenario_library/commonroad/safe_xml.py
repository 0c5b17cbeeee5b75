"""The one way this package parses XML: no entity is resolved, no DTD loaded, no network touched.

Entity declarations and external DTDs are refused before the parser sees the bytes, so an entity
expansion bomb or an external entity costs nothing; what the parser could still be handed is
checked again on the parsed document. Blank text, comments and processing instructions are dropped,
which also makes the tree smaller and the reading faster.
"""

from __future__ import annotations

import re
import threading
from typing import Any

from lxml import etree

from scenario_library.commonroad.errors import ScenarioFormatError

__all__ = ["parse_safely"]

_Element = etree._Element

_DOCTYPE_MARKERS = tuple(
    (encoding, "<!DOCTYPE".encode(encoding), "<!ENTITY".encode(encoding))
    for encoding in ("utf-8", "utf-16-le", "utf-16-be", "utf-32-le", "utf-32-be")
)
_BYTE_ORDER_MARKS = (b"\xff\xfe", b"\xfe\xff")
_FIRST_ELEMENT = re.compile(rb"<[A-Za-z_:]")
_EXTERNAL_ID = re.compile(r"<!DOCTYPE\s+[^\s>\[]+\s+(SYSTEM|PUBLIC)\b")


def _prolog(data: bytes) -> bytes:
    """What precedes the root element, where alone a DOCTYPE may stand; the whole document if a
    comment there could hide the root's true start."""
    match = _FIRST_ELEMENT.search(data)
    prolog = data if match is None else data[: match.start()]
    return data if b"<!--" in prolog else prolog


def _refuse_doctype(data: bytes, source: str) -> None:
    """Refuse entity declarations and external DTDs before the parser sees them."""
    wide = data.startswith(_BYTE_ORDER_MARKS) or b"\x00" in data[:4]
    if not wide:
        data = _prolog(data)
    for encoding, doctype, entity in _DOCTYPE_MARKERS if wide else _DOCTYPE_MARKERS[:1]:
        if data.find(entity) >= 0:
            raise ScenarioFormatError(
                "entity declarations are not allowed (entity expansion and external entities are refused)",
                path=source,
                line=_line_at(data, data.find(entity), encoding),
                element="!ENTITY",
            )
        start = data.find(doctype)
        if start < 0:
            continue
        head = data[start : start + 4096].decode(encoding, errors="replace")
        if "[" in head.split(">", 1)[0] or _EXTERNAL_ID.match(head):
            raise ScenarioFormatError(
                "a DOCTYPE with an internal subset or an external DTD is not allowed",
                path=source,
                line=_line_at(data, start, encoding),
                element="!DOCTYPE",
            )


def _line_at(data: bytes, offset: int, encoding: str) -> int:
    return data[:offset].decode(encoding, errors="replace").count("\n") + 1


_PARSERS = threading.local()


def _parser() -> etree.XMLParser:
    """This thread's parser, made once: a parser keeps no document between parses, and lxml
    advises one per thread rather than one shared (or one per parse, which costs time per file)."""
    parser: etree.XMLParser | None = getattr(_PARSERS, "parser", None)
    if parser is None:
        parser = _PARSERS.parser = etree.XMLParser(
            resolve_entities=False,
            no_network=True,
            load_dtd=False,
            dtd_validation=False,
            huge_tree=False,
            remove_blank_text=True,
            remove_comments=True,
            remove_pis=True,
        )
    return parser


def parse_safely(data: bytes, source: str) -> _Element:
    """Parse ``data`` with entities, DTDs and network access all refused.

    Raises
    ------
    ScenarioFormatError
        For a DOCTYPE that declares anything or names an external DTD (refused before parsing, so
        nothing is ever expanded or fetched), and for XML that is not well-formed.
    """
    _refuse_doctype(data, source)
    try:
        root = etree.fromstring(data, _parser())
    except etree.XMLSyntaxError as error:
        line = error.lineno if error.lineno else None
        raise ScenarioFormatError(f"not well-formed XML: {error.msg}", path=source, line=line) from error
    if root is None:
        raise ScenarioFormatError("empty document", path=source)
    docinfo: Any = root.getroottree().docinfo
    internal: Any = docinfo.internalDTD
    declares = internal is not None and (
        any(True for _ in internal.iterentities()) or any(True for _ in internal.iterelements())
    )
    if declares or docinfo.system_url or docinfo.public_id:
        raise ScenarioFormatError("a DOCTYPE with a DTD is not allowed", path=source, line=1)
    return root
