#!/usr/bin/env python3
"""check_sizes.py's prefilter: the lexer finds every brace block long enough to be a function
over the limit, wherever comments, strings, raw strings, characters and preprocessor lines put
braces, and leaves out the blocks that are no function (namespaces, classes, enums)."""
import pathlib
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import check_sizes  # noqa: E402


def body(lines: int, filler: str = "  x();") -> str:
    return "\n".join([filler] * lines)


class LongBlocks(unittest.TestCase):
    def test_a_function_as_long_as_the_threshold_is_found_a_shorter_one_not(self):
        text = f"void f() {{\n{body(8)}\n}}\nvoid g() {{\n{body(7)}\n}}\n"
        self.assertEqual(check_sizes.long_blocks(text, 10), [1])

    def test_namespaces_classes_and_enums_are_no_functions_but_their_members_are(self):
        text = (f"namespace a {{  // a class comment\nclass C {{\n void m() {{\n{body(9)}\n }}\n"
                f"}};\nenum E {{\n{body(12, ' V,')}\n}};\n}}  // namespace a\n")
        self.assertEqual(check_sizes.long_blocks(text, 10), [3])

    def test_braces_in_comments_strings_characters_and_directives_do_not_count(self):
        text = ("void f() {\n"
                "  // }\n"
                "  /* } { */\n"
                '  s = "}\\" }";\n'
                "  c = '}';\n"
                "  n = 1'000;\n"
                '  r = R"x(} ")" })x";\n'
                "#define CLOSE }\n"
                f"{body(4)}\n"
                "}\n")
        self.assertEqual(check_sizes.long_blocks(text, 13), [1])

    def test_a_comment_naming_a_class_before_a_function_does_not_hide_it(self):
        text = f"}}  // namespace\n\n// the class's helper\nint main() {{\n{body(9)}\n}}\n"
        self.assertEqual(check_sizes.long_blocks(text, 10), [4])

    def test_a_lambda_and_an_initializer_are_blocks_that_may_be_long(self):
        text = f"auto f = [] {{\n{body(9)}\n}};\nint t[] = {{\n{body(9, '1,')}\n}};\n"
        self.assertEqual(check_sizes.long_blocks(text, 10), [1, 12])


if __name__ == "__main__":
    unittest.main()
