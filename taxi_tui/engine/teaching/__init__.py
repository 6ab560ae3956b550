"""Teaching content: the lesson's pages, the quiz and the tutorial's comparison."""
