"""The lexer's and parser's fast paths give the trees, tokens and messages of the plain ones.

``parse_module`` reads each number aggregate (a robtarget literal ...) as one ``num_aggregate``
token and builds its nodes directly; ``parse_tokens(tokenize(...))`` reads the same text token by
token through the whole expression grammar. Both must agree on every module of the repository,
on generated programs and on fuzzed text; explicit trees, tokens and messages pin the cases where
a fast path starts or stops.
"""

import gc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rapid
from rapid.ast import Aggregate, Arg, Binary, Name, NumLit, Position, ProcCall, Unary
from rapid.exceptions import RapidSyntaxError
from rapid.lexer import NUM_AGGREGATE, Token, tokenize, tokenize_for_parser
from rapid.parser import Parser
from rapid.program import Move, ProgramSpec, Target, ToolSpec, WobjSpec

ROOT = Path(__file__).resolve().parents[2]
REPO_MODULES = sorted(
    [
        *ROOT.glob("rapid/modules/*.mod"),
        *ROOT.glob("tests/golden/**/*.mod"),
        *ROOT.glob("twin/controller/programs/*.mod"),
    ]
)


def _generated_program(seed: int, n: int = 60) -> str:
    """A paint program with random targets (negative, fractional and exponent numbers)."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-900, 900, size=(n, 3))
    quat = rng.normal(size=(n, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    conf = rng.integers(-2, 3, size=(n, 4))
    moves = [Move("MoveJ", Target(tuple(pos[0]), tuple(quat[0]), (0, 0, 0, 0)), 800.0, "fine")]
    for i in range(1, n):
        target = Target(tuple(pos[i]), tuple(quat[i]), tuple(int(c) for c in conf[i]))
        moves.append(Move("PaintL", target, 200.0 + 10 * (i % 4), "z5", 2 if i % 7 else 0))
    spec = ProgramSpec(
        "FastPaths",
        ("fast path test program",),
        ToolSpec("tGun", (0.0, 0.0, 250.0), (1.0, 0.0, 0.0, 0.0), 5.0, (0.0, 0.0, 125.0)),
        WobjSpec("wobjTest", (1200.0, -500.0, 300.0), (0.5, 0.5, -0.5, -0.5)),
        tuple(moves),
    )
    return rapid.generate_program(spec)[0].text


SOURCES = [(str(p.relative_to(ROOT)), p.read_text(encoding="utf-8")) for p in REPO_MODULES] + [
    (f"generated_{seed}.mod", _generated_program(seed)) for seed in (1, 2)
]


def test_the_repository_has_modules_to_compare():
    names = {Path(p).name for p, _ in SOURCES}
    assert {"EGM.mod", "Continuous.mod", "PointToPoint.mod", "Testing.mod"} <= names
    assert {"flat_panel_continuous.mod", "box_point_to_point.mod"} <= names


@pytest.mark.parametrize(("path", "text"), SOURCES, ids=[p for p, _ in SOURCES])
def test_module_tree_is_the_same_with_and_without_number_aggregate_tokens(path, text):
    fast = rapid.parse_module(text, path)
    plain = rapid.parse_tokens(tokenize(text, path), path)
    assert fast == plain


@pytest.mark.parametrize(("path", "text"), SOURCES, ids=[p for p, _ in SOURCES])
def test_number_aggregate_tokens_expand_to_the_plain_tokens(path, text):
    fast = tokenize_for_parser(text, path)
    expanded: list[Token] = []
    for tok in fast:
        if tok.kind != NUM_AGGREGATE:
            expanded.append(tok)
            continue
        assert tok.value == tok.text and tok.text.startswith("[")
        for inner in tokenize(tok.text, path)[:-1]:
            assert inner.line == 1
            expanded.append(inner._replace(line=tok.line, col=tok.col + inner.col - 1))
    assert expanded == tokenize(text, path, keep_comments=False)


def test_generated_programs_use_number_aggregate_tokens():
    kinds = [t.kind for t in tokenize_for_parser(_generated_program(1), "g.mod")]
    assert kinds.count(NUM_AGGREGATE) >= 60  # every robtarget, speeddata, the work object frame


def _p(line: int, col: int, file: str = "e") -> Position:
    return Position(file, line, col)


def test_number_aggregate_tree_with_signs_blanks_and_empty_lists():
    text = "[[1, -2.5],[ - 3 ,4E2 ],[],.5]"
    expected = Aggregate(
        (
            Aggregate(
                (NumLit(1.0, "1", _p(1, 3)), Unary("-", NumLit(2.5, "2.5", _p(1, 7)), _p(1, 6))),
                _p(1, 2),
            ),
            Aggregate(
                (
                    Unary("-", NumLit(3.0, "3", _p(1, 16)), _p(1, 14)),
                    NumLit(400.0, "4E2", _p(1, 19)),
                ),
                _p(1, 12),
            ),
            Aggregate((), _p(1, 25)),
            NumLit(0.5, ".5", _p(1, 28)),
        ),
        _p(1, 1),
    )
    assert [t.kind for t in tokenize_for_parser(text, "e")] == [NUM_AGGREGATE, "eof"]
    assert rapid.parse_expression(text, "e") == expected


def test_a_sign_before_a_term_covers_the_whole_term():
    # "-1 * 2" is -(1 * 2) (the sign is the sum's), "2 * -1" signs the primary only.
    one, two = NumLit(1.0, "1", _p(1, 2)), NumLit(2.0, "2", _p(1, 6))
    assert rapid.parse_expression("-1 * 2", "e") == Unary(
        "-", Binary("*", one, two, _p(1, 4)), _p(1, 1)
    )
    right = Unary("-", NumLit(1.0, "1", _p(1, 6)), _p(1, 5))
    assert rapid.parse_expression("2 * -1", "e") == Binary(
        "*", NumLit(2.0, "2", _p(1, 1)), right, _p(1, 3)
    )


def test_call_arguments_tree():
    (stmt,) = rapid.parse_statements("MoveL p1, v100, z10, tool0 \\WObj:=wobj0;", "s")
    names = [("p1", 7), ("v100", 11), ("z10", 17), ("tool0", 22)]
    args = tuple(Arg(None, Name(n, _p(1, c, "s")), _p(1, c, "s")) for n, c in names)
    wobj = Arg("WObj", Name("wobj0", _p(1, 35, "s")), _p(1, 28, "s"))
    assert stmt == ProcCall("MoveL", (*args, wobj), _p(1, 1, "s"))


@pytest.mark.parametrize(
    "text",
    [
        "a",
        "a ; x",
        "a ) x",
        "a.b , x",
        "a{1} , x",
        "f(1, \\x:=2) ]",
        "1 ,",
        "1 (",
        "-1 , 2",
        "+2 ;",
        "- 1 * 2 ,",
        '"*" * 2',
        '"s" "*"',
        "TRUE AND b",
        "1 - 2 < 3 AND NOT b OR c XOR d",
        "[1,2] + [3] ,",
        "[1,2] {1}",
        "x DIV 2 MOD 3",
        "(1) ;",
    ],
)
def test_single_token_fast_path_matches_the_precedence_chain(text):
    # Parser.expr() builds a lone literal or name directly; Parser.or_expr() is the full chain.
    for tokens in (tokenize(text, "e", keep_comments=False), tokenize_for_parser(text, "e")):
        fast, chain = Parser(tokens, "e"), Parser(tokens, "e")
        assert fast.expr() == chain.or_expr()
        assert fast.i == chain.i


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("MODULE [1,2]\nENDMODULE\n", "t.mod:1:8: expected the module name, found symbol '['"),
        (
            "MODULE M\n  CONST num a{2} := [1,2] [3];\nENDMODULE\n",
            "t.mod:2:27: expected ';' after the declaration, found symbol '['",
        ),
        (
            "MODULE M\n  CONST num a{2} := [1,];\nENDMODULE\n",
            "t.mod:2:24: expected an expression (number, string, name, '(' or '['), "
            "found symbol ']'",
        ),
        (
            "MODULE M\n  CONST num a{2} := [1 2];\nENDMODULE\n",
            "t.mod:2:24: expected ']' to close the aggregate, found number '2'",
        ),
        (
            "MODULE M\n  CONST num a{2} := [1,2;\nENDMODULE\n",
            "t.mod:2:25: expected ']' to close the aggregate, found symbol ';'",
        ),
        (
            "MODULE M\n  CONST num a{2} := [1,2]];\nENDMODULE\n",
            "t.mod:2:26: expected ';' after the declaration, found symbol ']'",
        ),
        (
            "MODULE M\n  PROC main()\n    [1,2];\n  ENDPROC\nENDMODULE\n",
            "t.mod:3:5: expected a statement (assignment, procedure call, IF, WHILE, ...), "
            "found symbol '['",
        ),
        (
            "MODULE M\n  PROC main()\n    IF a [1];\n  ENDPROC\nENDMODULE\n",
            "t.mod:3:10: expected THEN or a statement, found symbol '['",
        ),
        (
            'MODULE M\n  VAR string s := "ab"";\nENDMODULE\n',
            "t.mod:2:23: unterminated string (missing closing '\"')",
        ),
        (
            "MODULE M\n  VAR num _a;\nENDMODULE\n",
            "t.mod:2:11: identifier charset (a letter A-Z/a-z, then letters, digits or _): "
            "'_' is not allowed here",
        ),
        (
            "MODULE M\n  VAR num \u00e9;\nENDMODULE\n",
            "t.mod:2:11: identifier charset (a letter A-Z/a-z, then letters, digits or _): "
            "'\u00e9' is not allowed here",
        ),
        ("MODULE M\n  VAR num a := 1 $ 2;\nENDMODULE\n", "t.mod:2:18: unexpected character '$'"),
    ],
)
def test_error_messages_at_and_around_number_aggregates(text, message):
    with pytest.raises(RapidSyntaxError) as fast:
        rapid.parse_module(text, "t.mod")
    assert str(fast.value) == message
    with pytest.raises(RapidSyntaxError) as plain:
        rapid.parse_tokens(tokenize(text, "t.mod"), "t.mod")
    assert str(plain.value) == message


def test_tokens_of_tricky_spellings():
    tokens = tokenize('If x  \t\n  a.b:=.5+1.;"ab""" !c\n9E+09 1e', "t")
    assert [(t.kind, t.value, t.line, t.col, t.text) for t in tokens] == [
        ("keyword", "IF", 1, 1, "If"),
        ("ident", "x", 1, 4, "x"),
        ("ident", "a", 2, 3, "a"),
        ("op", ".", 2, 4, "."),
        ("ident", "b", 2, 5, "b"),
        ("op", ":=", 2, 6, ":="),
        ("num", ".5", 2, 8, ".5"),
        ("op", "+", 2, 10, "+"),
        ("num", "1.", 2, 11, "1."),
        ("op", ";", 2, 13, ";"),
        ("string", 'ab"', 2, 14, '"ab"""'),
        ("comment", "c", 2, 21, "!c"),
        ("num", "9E+09", 3, 1, "9E+09"),
        ("num", "1", 3, 7, "1"),
        ("ident", "e", 3, 8, "e"),
        ("eof", "", 3, 9, ""),
    ]


def _outcome(parse, text: str) -> object:
    try:
        return parse(text)
    except RapidSyntaxError as exc:
        return str(exc)


@settings(max_examples=400, derandomize=True, deadline=None)
@given(st.text(alphabet="[[]],,,--+ 12.5eE\t;xa\u0663", max_size=24))
def test_fuzzed_aggregates_parse_and_fail_the_same_both_ways(body):
    text = f"MODULE M\n  CONST num a{{3}} := [{body};\n  VAR num b := [1,{body}];\nENDMODULE\n"
    fast = _outcome(lambda t: rapid.parse_module(t, "f.mod"), text)
    plain = _outcome(lambda t: rapid.parse_tokens(tokenize(t, "f.mod"), "f.mod"), text)
    assert fast == plain


@pytest.mark.parametrize("body", ["[\u0663]", "[1, \u0663.5]", "[.\u0663]", "\u0663e\u0663"])
def test_numbers_with_non_ascii_digits_are_plain_tokens(body):
    # \d in the number pattern matches any Unicode decimal digit (float() reads them too).
    text = f"MODULE M\n  CONST num a{{2}} := {body};\nENDMODULE\n"
    assert NUM_AGGREGATE not in [t.kind for t in tokenize_for_parser(text, "u.mod")]
    assert rapid.parse_module(text, "u.mod") == rapid.parse_tokens(tokenize(text, "u.mod"), "u.mod")


def test_parse_module_restores_the_garbage_collector_state():
    good = "MODULE M\n  VAR num a := 1;\nENDMODULE\n"
    assert gc.isenabled()
    rapid.parse_module(good, "g.mod")
    assert gc.isenabled()
    with pytest.raises(RapidSyntaxError):
        rapid.parse_module("MODULE M\n  VAR num a := ;\nENDMODULE\n", "g.mod")
    assert gc.isenabled()
    gc.disable()
    try:
        rapid.parse_module(good, "g.mod")
        assert not gc.isenabled()
    finally:
        gc.enable()
