# One C format for the repository (issue 15): .clang-format (clang-format 14, Debian's
# clang-format package, installed by make setup).
#   make format        rewrite every tracked .c / .h in place
#   make format-check  list the files that differ from the format; fails if any (the tools
#                      suite runs it)
CLANG_FORMAT ?= clang-format
FORMAT_FILES = $(shell git ls-files '*.c' '*.h')

format:
	$(CLANG_FORMAT) -i $(FORMAT_FILES)

format-check:
	@bad=$$(for f in $(FORMAT_FILES); do \
	    $(CLANG_FORMAT) --dry-run --Werror "$$f" >/dev/null 2>&1 || echo "$$f"; done); \
	if [ -n "$$bad" ]; then echo "format-check: not in the .clang-format style (make format):"; \
	    echo "$$bad" | sed 's/^/  /'; exit 1; fi; \
	echo "format-check: $(words $(FORMAT_FILES)) C files in the .clang-format style"

.PHONY: format format-check
