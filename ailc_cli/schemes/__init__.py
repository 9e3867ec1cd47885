"""The book's AILC schemes, one module per chapter, and the classical laws."""
