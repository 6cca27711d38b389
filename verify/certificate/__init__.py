"""The certificate of a campaign: pass/fail rules (:mod:`~verify.certificate.rules`), their
aggregation over sets and oracles (:mod:`~verify.certificate.aggregate`) and the printed
table (:mod:`~verify.certificate.summary`). The artifact itself is
:class:`verify.artifacts.certificate.Certificate`.
"""
