"""The course beside ptsmc: exercises and their checkers, the student edition, the book, the explorer."""
