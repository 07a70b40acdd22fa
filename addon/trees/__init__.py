"""The shader trees: classic materials' node trees, lights' shared groups, the heatmap."""
