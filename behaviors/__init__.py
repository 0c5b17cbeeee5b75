"""The paper's driving behaviors (section III-C) and arbitration graphs (III-D, Fig. 2 and Fig. 5).

``behaviors.graphs.automated_driving()`` and ``behaviors.graphs.paper_experiment()`` build the graphs;
``behaviors.situation`` holds the vocabulary, the domain ``DOMAIN`` and the extraction.
"""
