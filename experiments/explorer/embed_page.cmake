# Writes explorer_page.h: explorer.html with explorer.css and explorer.js put in place
# of its /*@CSS@*/ and /*@JS@*/ markers, as one raw string literal.
file(READ ${PAGE_DIR}/explorer.html html)
file(READ ${PAGE_DIR}/explorer.css css)
file(READ ${PAGE_DIR}/explorer.js js)
string(REPLACE "/*@CSS@*/" "${css}" html "${html}")
string(REPLACE "/*@JS@*/" "${js}" html "${html}")
file(WRITE ${OUT}.tmp "// Generated from experiments/explorer/page/ by embed_page.cmake; do not edit.\n#pragma once\nnamespace ibatm {\ninline constexpr const char* kExplorerPage = R\"ibatm_page(${html})ibatm_page\";\n}\n")
file(RENAME ${OUT}.tmp ${OUT})
