"""Tokenizer for RAPID source text: identifiers, reserved words, numbers, strings, operators.

Reserved words are case-insensitive; their token value is upper case and ``text`` keeps the
spelling of the source (lint checks it). Comments (``!`` to end of line) are kept as tokens so
lint can see them; the parser skips them.

Speed: each line is split by one ``findall`` of a master pattern into (blanks, token) pairs and
the first character of a token gives its kind. For the parser, :func:`tokenize_for_parser` also
reads a whole aggregate of numbers (a robtarget literal: most of a paint program) as one
``num_aggregate`` token. The cyclic garbage collector is paused while the list is built.
"""

import re
from typing import NamedTuple

from rapid.exceptions import RapidSyntaxError
from rapid.gc_pause import gc_paused

IDENT = "ident"
KEYWORD = "keyword"
NUM = "num"
STRING = "string"
OP = "op"
COMMENT = "comment"
EOF = "eof"

# The reserved words of RAPID (RAPID Kernel reference). Any of them is a KEYWORD token.
RESERVED_WORDS: frozenset[str] = frozenset(
    [
        "ALIAS",
        "AND",
        "BACKWARD",
        "CASE",
        "CONNECT",
        "CONST",
        "DEFAULT",
        "DIV",
        "DO",
        "ELSE",
        "ELSEIF",
        "ENDFOR",
        "ENDFUNC",
        "ENDIF",
        "ENDMODULE",
        "ENDPROC",
        "ENDRECORD",
        "ENDTEST",
        "ENDTRAP",
        "ENDWHILE",
        "ERROR",
        "EXIT",
        "FALSE",
        "FOR",
        "FROM",
        "FUNC",
        "GOTO",
        "IF",
        "INOUT",
        "LOCAL",
        "MOD",
        "MODULE",
        "NOSTEPIN",
        "NOT",
        "NOVIEW",
        "OR",
        "PERS",
        "PROC",
        "RAISE",
        "READONLY",
        "RECORD",
        "RETRY",
        "RETURN",
        "STEP",
        "SYSMODULE",
        "TASK",
        "TEST",
        "THEN",
        "TO",
        "TRAP",
        "TRUE",
        "TRYNEXT",
        "UNDO",
        "VAR",
        "VIEWONLY",
        "WHILE",
        "WITH",
        "XOR",
    ]
)

IDENTIFIER_CHARSET_ERROR = "identifier charset (a letter A-Z/a-z, then letters, digits or _)"

OPERATORS: frozenset[str] = frozenset(
    [
        ":=",
        "<>",
        "<=",
        ">=",
        "<",
        ">",
        "=",
        "+",
        "-",
        "*",
        "/",
        "(",
        ")",
        "[",
        "]",
        "{",
        "}",
        ",",
        ";",
        "\\",
        ".",
        "|",
        "?",
        "%",
        ":",
    ]
)


class Token(NamedTuple):
    """One token.

    Attributes:
        kind: one of ``ident``, ``keyword``, ``num``, ``string``, ``op``, ``comment``, ``eof``
            (and ``num_aggregate`` from :func:`tokenize_for_parser` only).
        value: identifier as written, keyword in upper case, number text, string contents
            (escapes resolved), operator text, comment text after ``!``, or the aggregate's
            source text.
        line: 1-based line of the first character.
        col: 1-based column of the first character.
        text: the exact source text of the token.

    """

    kind: str
    value: str
    line: int
    col: int
    text: str


NUM_AGGREGATE = "num_aggregate"

# The spelling of a number (RAPID num literal): 12, 1.5, .5, 1., 9E9, 9E+09.
NUMBER_PATTERN = r"(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
# The same spelling with possessive quantifiers (no backtracking, for speed) and ASCII digits
# only (``\d`` also matches other Unicode digits; a number with one is left to the plain tokens).
_NUMBER_POSSESSIVE = r"(?>[0-9]++(?:\.[0-9]*+)?+|\.[0-9]++)(?:[eE][+-]?[0-9]++)?+"
_SIGNED_NUM = rf"(?:-[ ]*+)?+{_NUMBER_POSSESSIVE}"
_FLAT_NUM_AGGREGATE = rf"\[[ ]*+(?:{_SIGNED_NUM}[ ]*+(?:,[ ]*+{_SIGNED_NUM}[ ]*+)*+)?+\]"
_ITEM = rf"(?:{_FLAT_NUM_AGGREGATE}|{_SIGNED_NUM})"
# An aggregate of numbers (optionally signed) and flat number aggregates on one line, spaces
# only: the literal of a robtarget, jointtarget, speeddata, pose... (``[[1,2,3],[1,0,0,0]]``).
NUM_AGGREGATE_PATTERN = rf"\[[ ]*+(?:{_ITEM}[ ]*+(?:,[ ]*+{_ITEM}[ ]*+)*+)?+\]"

# Blanks, then one token of one line (tokens never span lines); findall gives (blanks, token)
# pairs. The most frequent kinds come first; where two alternatives can start alike the longer
# comes first (":=" before ":", a number before ".", an aggregate before "[").
_LINE_TOKEN_TEMPLATE = r"""([ \t\r\f]*+)(
    [A-Za-z][A-Za-z0-9_]*+
    |:=|<>|<=|>=|[<>=+\-*/(){{}},;\\|?%:\]]
    {aggregate}
    |{num}
    |[.\[]
    |"(?:[^"\n]|"")*"
    |![^\n]*+
    |[^ \t\r\f])"""
_LINE_TOKEN_RE = re.compile(
    _LINE_TOKEN_TEMPLATE.format(aggregate="", num=NUMBER_PATTERN), re.VERBOSE
)
_LINE_TOKEN_AGGREGATE_RE = re.compile(
    _LINE_TOKEN_TEMPLATE.format(aggregate="|" + NUM_AGGREGATE_PATTERN, num=NUMBER_PATTERN),
    re.VERBOSE,
)

# What the first character of a token says about its kind ("." and "[" also need the length,
# '"' alone is an unterminated string; any other character is an error).
_WORD, _NUMBER, _OPERATOR, _STRING, _COMMENT, _DOT, _BRACKET = range(7)
_KIND_OF_FIRST_CHAR: dict[str, int] = {
    **dict.fromkeys("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz", _WORD),
    **dict.fromkeys("0123456789", _NUMBER),
    **dict.fromkeys("<>=+-*/(){},;\\|?%:]", _OPERATOR),
    '"': _STRING,
    "!": _COMMENT,
    ".": _DOT,
    "[": _BRACKET,
}
# Reserved words as usually spelled (upper, lower, title case) -> the word; others via upper().
_RESERVED_SPELLINGS: dict[str, str] = {
    spelling: word for word in RESERVED_WORDS for spelling in (word, word.lower(), word.title())
}

_ESCAPE_RE = re.compile(r'""|\\\\|\\([0-9A-Fa-f]{2})')


def unescape_string(body: str) -> str:
    r"""Resolve RAPID string escapes: ``""`` is a quote, ``\\`` a backslash, ``\hh`` a character."""

    def repl(match: re.Match[str]) -> str:
        text = match.group(0)
        if text == '""':
            return '"'
        if text == "\\\\":
            return "\\"
        return chr(int(match.group(1), 16))

    return _ESCAPE_RE.sub(repl, body)


def tokenize(text: str, path: str = "<rapid>", keep_comments: bool = True) -> list[Token]:
    """Split RAPID source ``text`` into tokens, ending with one ``eof`` token.

    Raises:
        RapidSyntaxError: an unexpected character or an unterminated string (file:line:col).

    """
    with gc_paused():
        return _scan(text, path, keep_comments, _LINE_TOKEN_RE)


def tokenize_for_parser(text: str, path: str = "<rapid>") -> list[Token]:
    """Tokens as :func:`tokenize` without comments, but each number aggregate is one token.

    A ``num_aggregate`` token (``value`` and ``text`` the aggregate's source, e.g.
    ``[[1,2,3],[1,0,0,0]]``; see ``NUM_AGGREGATE_PATTERN``) stands for the tokens it spans; the
    parser builds its nodes directly (speed: robtarget literals are most of a paint program).

    Raises:
        RapidSyntaxError: as :func:`tokenize`, for the same text at the same place.

    """
    with gc_paused():
        return _scan(text, path, False, _LINE_TOKEN_AGGREGATE_RE)


def _scan(text: str, path: str, keep_comments: bool, line_token_re: re.Pattern[str]) -> list[Token]:
    tokens: list[Token] = []
    append = tokens.append
    new = tuple.__new__  # Token(...) without the Python-level __new__ of NamedTuple (speed)
    kind_of = _KIND_OF_FIRST_CHAR.get
    reserved_spelling = _RESERVED_SPELLINGS.get
    reserved = RESERVED_WORDS
    findall = line_token_re.findall
    lines = text.split("\n")
    for line, line_text in enumerate(lines, 1):
        col = 1
        for blanks, token_text in findall(line_text):
            if blanks:
                col += len(blanks)
            kind = kind_of(token_text[0])
            if kind == _WORD:
                word = reserved_spelling(token_text)
                if word is None:
                    upper = token_text.upper()
                    word = upper if upper in reserved else None
                if word is None:
                    append(new(Token, (IDENT, token_text, line, col, token_text)))
                else:
                    append(new(Token, (KEYWORD, word, line, col, token_text)))
            elif kind == _OPERATOR:
                append(new(Token, (OP, token_text, line, col, token_text)))
            elif kind == _NUMBER or (kind == _DOT and len(token_text) > 1):
                append(new(Token, (NUM, token_text, line, col, token_text)))
            elif kind == _BRACKET and len(token_text) > 1:
                append(new(Token, (NUM_AGGREGATE, token_text, line, col, token_text)))
            elif kind in (_DOT, _BRACKET):
                append(new(Token, (OP, token_text, line, col, token_text)))
            elif kind == _STRING and len(token_text) > 1:
                value = unescape_string(token_text[1:-1])
                append(new(Token, (STRING, value, line, col, token_text)))
            elif kind == _COMMENT:
                if keep_comments:
                    append(new(Token, (COMMENT, token_text[1:], line, col, token_text)))
            elif token_text[0].isdecimal():  # a number that starts with a non-ASCII digit
                append(new(Token, (NUM, token_text, line, col, token_text)))
            else:
                raise _bad_character(path, line, col, token_text)
            col += len(token_text)
    append(Token(EOF, "", len(lines), len(lines[-1]) + 1, ""))
    return tokens


def _bad_character(path: str, line: int, col: int, char: str) -> RapidSyntaxError:
    """The error for a character that starts no token (``"`` alone: an unterminated string)."""
    if char == '"':
        return RapidSyntaxError(path, line, col, "unterminated string (missing closing '\"')")
    if char == "_" or char.isalnum():
        return RapidSyntaxError(
            path, line, col, f"{IDENTIFIER_CHARSET_ERROR}: {char!r} is not allowed here"
        )
    return RapidSyntaxError(path, line, col, f"unexpected character {char!r}")


_IDENTIFIER_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,31}")


def is_identifier(name: str) -> bool:
    """True for a valid RAPID name: letter, then letters/digits/_, <= 32 chars, not reserved."""
    return _IDENTIFIER_RE.fullmatch(name) is not None and name.upper() not in RESERVED_WORDS
